// `placekb footprint set TYPE circle D | set TYPE box L W | list [--json] | import FILE`:
// each type's outline on the table (the `footprints` table, SPEC §8), in metres. The
// arrangement model's keep-out and `placekb evaluate` use them.
#include <fmt/format.h>

#include <memory>

#include "base/error.h"
#include "cli/command.h"
#include "cli/json.h"
#include "db/store.h"
#include "learner/footprint.h"

namespace {

using namespace placekb;

struct Options {
  std::string type, shape, file;
  std::vector<double> sizes;
  bool json = false;
};

const cli::Registrar reg{
    "footprint", "Set, list or import object footprints (circle D | box L W, metres)",
    [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.require_subcommand(1);
      auto* set =
          sub.add_subcommand("set", "Set TYPE's footprint: circle DIAMETER | box LENGTH WIDTH");
      set->add_option("TYPE", o->type, "VR type, or * for the fallback")->required();
      set->add_option("SHAPE", o->shape, "circle or box")
          ->required()
          ->check(CLI::IsMember({"circle", "box"}));
      set->add_option("SIZES", o->sizes, "diameter, or length and width (m)")
          ->required()
          ->expected(1, 2);
      auto* list = sub.add_subcommand("list", "Print every footprint");
      list->add_flag("--json", o->json, "Write JSON");
      auto* imp =
          sub.add_subcommand("import", "Import a CSV with the header type,shape,length,width");
      imp->add_option("FILE", o->file)->required()->check(CLI::ExistingFile);
      for (auto* c : {set, list, imp}) c->fallthrough();
      return [o, set, list, imp](const cli::Context& ctx) {
        // set and import create a store (SPEC §11); list only reads.
        auto store = cli::open_store(
            ctx.db_path, set->parsed() || imp->parsed() ? cli::Access::Create : cli::Access::Read);
        if (set->parsed()) {
          learner::Footprint f;
          if (o->shape == "box") {
            if (o->sizes.size() != 2)
              throw Error(Error::Kind::Usage, "footprint set TYPE box LENGTH WIDTH");
            f = {learner::Footprint::Shape::Box, o->sizes[0], o->sizes[1]};
          } else {
            if (o->sizes.size() != 1)
              throw Error(Error::Kind::Usage, "footprint set TYPE circle DIAMETER");
            f = {learner::Footprint::Shape::Circle, o->sizes[0], o->sizes[0]};
          }
          learner::set_footprint(store, o->type, f);
          return 0;
        }
        if (imp->parsed()) {
          const size_t n = learner::import_footprints(store, o->file);
          fmt::print("{}: {} footprints\n", o->file, n);
          return 0;
        }
        (void)list;
        const auto rows = learner::list_footprints(store);
        if (o->json) {
          fmt::print("[");
          for (size_t i = 0; i < rows.size(); ++i) {
            const auto& r = rows[i];
            const bool box = r.footprint.shape == learner::Footprint::Shape::Box;
            fmt::print("{}\n{{\"type\":{},\"shape\":\"{}\",\"length\":{}", i ? "," : "",
                       cli::json_string(r.type), learner::shape_name(r.footprint.shape),
                       r.footprint.length);
            if (box) fmt::print(",\"width\":{}", r.footprint.width);
            fmt::print(",\"builtin\":{}}}", r.builtin ? "true" : "false");
          }
          fmt::print("{}]\n", rows.empty() ? "" : "\n");
          return 0;
        }
        size_t w = 4;
        for (const auto& r : rows) w = std::max(w, r.type.size());
        fmt::print("{:<{}}  {:<6}  {:>6}  {:>6}\n", "type", w, "shape", "length", "width");
        for (const auto& r : rows) {
          const bool box = r.footprint.shape == learner::Footprint::Shape::Box;
          fmt::print("{:<{}}  {:<6}  {:>6.3f}  {:>6}{}\n", r.type, w,
                     learner::shape_name(r.footprint.shape), r.footprint.length,
                     box ? fmt::format("{:.3f}", r.footprint.width) : "",
                     r.builtin ? "" : "  (user)");
        }
        return 0;
      };
    }};

}  // namespace
