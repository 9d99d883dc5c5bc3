// `placekb seats [--json] [--png FILE] [--svg FILE] [--replace] [--kitchen..--table..]`: the
// learned seats of the arrangement model (SPEC §8): per key, each seat's index, position, facing
// (radians, from the person into the table) and weight, and the number of dish and cutlery
// placements it holds. --png/--svg draw the layout of one key (learner::render_seats_*):
// the seats with their facing and every type's model placed at each seat, into a new file or
// one placekb drew (cli/picture_options.h; other files with --replace).
#include <fmt/format.h>

#include <memory>

#include "cli/command.h"
#include "cli/json.h"
#include "cli/picture_options.h"
#include "db/store.h"
#include "learner/arrangement.h"
#include "learner/render.h"

namespace {

using namespace placekb;

struct Options {
  std::optional<std::string> kitchen, human, context, table;
  bool json = false;
  cli::PictureOptions pictures;
};

// The picture of one key's layout: each type's costmap with nothing placed is its
// seat-relative model at every seat (or its table-level model).
learner::SeatPicture seat_picture(learner::ArrangementEngine& ae, const learner::Arrangement& a) {
  learner::SeatPicture pic;
  pic.title = fmt::format("learned seats ({})", a.seats.size());
  pic.subtitle =
      fmt::format("{} / {} / {} / {}", a.key.kitchen, a.key.human, a.key.context, a.key.table);
  pic.table = ae.surface_box(a.key);
  for (const auto& s : a.seats) pic.seats.push_back({s.x, s.y, s.facing, s.weight});
  for (const auto& [type, model] : a.models) {
    auto cm = learner::arrangement_costmap(a, type, {}, ae.footprints());
    pic.types.push_back({type, std::move(cm.components)});
  }
  return pic;
}

const cli::Registrar reg{
    "seats", "Print the learned seats (arrangement model)", [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.add_option("--kitchen", o->kitchen, "Only this kitchen");
      sub.add_option("--human", o->human, "Only this human");
      sub.add_option("--context", o->context, "Only this context");
      sub.add_option("--table", o->table, "Only this table");
      sub.add_flag("--json", o->json, "Write JSON");
      o->pictures.add(sub, "the seat layout of the key");
      return [o](const cli::Context& ctx) {
        const auto replaced = o->pictures.check(ctx);
        auto store = cli::open_store(ctx.db_path, cli::Access::Read);
        std::vector<learner::Arrangement> all;
        for (const auto& key : learner::arrangement_keys(store)) {
          if ((o->kitchen && *o->kitchen != key.kitchen) || (o->human && *o->human != key.human) ||
              (o->context && *o->context != key.context) || (o->table && *o->table != key.table))
            continue;
          if (auto a = learner::load_arrangement(store, key)) all.push_back(std::move(*a));
        }
        if (o->pictures.any()) {
          if (all.size() != 1) {
            fmt::print(stderr,
                       "placekb seats: {} keys have seats; a picture shows one (choose with "
                       "--kitchen, --human, --context, --table)\n",
                       all.size());
            return 1;
          }
          learner::ArrangementEngine ae(store);
          const learner::SeatPicture pic = seat_picture(ae, all[0]);
          if (!o->pictures.png.empty()) learner::render_seats_png(pic, o->pictures.png);
          if (!o->pictures.svg.empty()) learner::render_seats_svg(pic, o->pictures.svg);
          cli::PictureOptions::print_report("seats", replaced);
        }
        if (o->json) {
          fmt::print("[");
          bool first = true;
          for (const auto& a : all)
            for (size_t i = 0; i < a.seats.size(); ++i) {
              const auto& s = a.seats[i];
              fmt::print(
                  "{}\n{{\"kitchen\":{},\"human\":{},\"context\":{},\"table\":{},\"index\":{},"
                  "\"x\":{},\"y\":{},\"facing\":{},\"weight\":{},\"n\":{}}}",
                  first ? "" : ",", cli::json_string(a.key.kitchen), cli::json_string(a.key.human),
                  cli::json_string(a.key.context), cli::json_string(a.key.table), i, s.x, s.y,
                  s.facing, s.weight, s.n);
              first = false;
            }
          fmt::print("{}]\n", first ? "" : "\n");
          return 0;
        }
        if (all.empty()) {
          fmt::print(stderr,
                     "no seats learned (placekb learn fits them from dish and cutlery "
                     "placements)\n");
          return 0;
        }
        for (const auto& a : all) {
          fmt::print("key: {}/{}/{}/{}  ({} seats)\n", a.key.kitchen, a.key.human, a.key.context,
                     a.key.table, a.seats.size());
          fmt::print("{:>4}  {:>8}  {:>8}  {:>8}  {:>6}  {:>4}\n", "seat", "x", "y", "facing",
                     "weight", "n");
          for (size_t i = 0; i < a.seats.size(); ++i) {
            const auto& s = a.seats[i];
            fmt::print("{:>4}  {:>8.3f}  {:>8.3f}  {:>8.3f}  {:>6.3f}  {:>4}\n", i, s.x, s.y,
                       s.facing, s.weight, s.n);
          }
        }
        return 0;
      };
    }};

}  // namespace
