// `placekb locate TYPE [--storage] [--kitchen..--table..] [--json]`: the symbolic
// location of TYPE (SPEC §4): where it is put (destination) or kept (storage). The first
// line is the location, the second the VR type TYPE stood for ("type: cup -> GlassRound").
#include <fmt/format.h>

#include <memory>

#include "cli/command.h"
#include "cli/costmap_options.h"
#include "db/store.h"
#include "learner/costmap.h"

namespace {

using namespace placekb;

struct Options {
  std::string type;
  cli::KeyOptions key;
  bool json = false;
};

const cli::Registrar reg{
    "locate", "The symbolic location (surface) of TYPE: destination, or --storage",
    [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.add_option("TYPE", o->type, "Object type: a VR type or an alias (spoon)")->required();
      o->key.add(sub);
      sub.add_flag("--json", o->json, "JSON output");
      return [o](const cli::Context& ctx) {
        auto store = cli::open_store(ctx.db_path, cli::Access::Read);
        learner::CostmapEngine engine(store);
        const auto key = engine.resolve_key(o->key.filter());
        const auto role = o->key.role();
        const auto resolved = engine.resolve_type(o->type, key, role);
        const auto loc = engine.symbolic_location(resolved.type, key, role);
        if (o->json)
          fmt::print(R"({{"type":{},{},"role":"{}","key":{},"location":{}}})"
                     "\n",
                     cli::json_string(resolved.type), cli::json_resolution(resolved),
                     learner::role_name(role), cli::json_key(key), cli::json_string(loc));
        else
          fmt::print("{}\ntype: {}\n", loc, cli::resolution_text(resolved));
        return 0;
      };
    }};

}  // namespace
