// `placekb alias add ALIAS TYPE | remove ALIAS [TYPE] | list [--json]`: the table that
// maps CRAM names (bowl, BOWL) to VR types (SPEC §6). Aliases match case-insensitively.
#include <fmt/format.h>

#include "cli/command.h"
#include "cli/json.h"
#include "db/aliases.h"
#include "db/store.h"

namespace {

using placekb::cli::json_string;

// `alias add` to a type that no placement, model or logged entity has: the alias is
// stored (the type may come with later data), and stderr says so and how to see the
// types there are, with the placement types (a typo of one shows).
void warn_unknown_type(const placekb::db::Store& store, const std::string& type) {
  const std::vector<std::string> known = placekb::db::placement_types(store);
  std::string list;
  for (size_t i = 0; i < known.size() && i < 12; ++i) list += (i ? ", " : "") + known[i];
  if (known.size() > 12) list += ", ...";
  fmt::print(stderr,
             "placekb alias: warning: no placement, model or logged entity in this store has "
             "type '{}'; the alias is stored and applies once such data is added (a type may be "
             "learned later). The known types: `placekb placements` lists the stored "
             "placements with their types ({}), `placekb stats` the logged entity classes\n",
             type, list.empty() ? "none stored yet" : "here: " + list);
}

const placekb::cli::Registrar reg{
    "alias", "Manage type aliases (CRAM name -> VR type)", [](CLI::App& sub) {
      struct Opts {
        std::string alias, type;
        bool json = false;
      };
      auto o = std::make_shared<Opts>();
      sub.require_subcommand(1);
      auto* add = sub.add_subcommand("add", "Add ALIAS -> TYPE");
      add->add_option("ALIAS", o->alias)->required();
      add->add_option("TYPE", o->type)->required();
      auto* rm = sub.add_subcommand("remove", "Remove ALIAS -> TYPE, or every type of ALIAS");
      rm->add_option("ALIAS", o->alias)->required();
      rm->add_option("TYPE", o->type);
      auto* ls = sub.add_subcommand("list", "List aliases");
      for (auto* c : {add, rm, ls}) c->fallthrough();  // `alias add A T --db F`
      ls->add_flag("--json", o->json, "Write JSON");
      return [o, add, rm, ls](const placekb::cli::Context& ctx) {
        auto store =
            placekb::cli::open_store(ctx.db_path, add->parsed()  ? placekb::cli::Access::Create
                                                  : rm->parsed() ? placekb::cli::Access::Write
                                                                 : placekb::cli::Access::Read);
        if (add->parsed()) {
          placekb::db::add_alias(store, o->alias, o->type);
          fmt::print("{} -> {}\n", o->alias, o->type);
          if (!placekb::db::is_stored_type(store, o->type)) warn_unknown_type(store, o->type);
        } else if (rm->parsed()) {
          std::optional<std::string_view> t;
          if (!o->type.empty()) t = o->type;
          placekb::db::remove_alias(store, o->alias, t);
        } else if (ls->parsed()) {
          auto all = placekb::db::list_aliases(store);
          if (o->json) {
            fmt::print("[");
            for (size_t i = 0; i < all.size(); ++i)
              fmt::print("{}\n{{\"alias\":{},\"type\":{},\"builtin\":{}}}", i ? "," : "",
                         json_string(all[i].alias), json_string(all[i].type),
                         all[i].builtin ? "true" : "false");
            fmt::print("{}]\n", all.empty() ? "" : "\n");
          } else {
            size_t w = 5;
            for (const auto& a : all) w = std::max(w, a.alias.size());
            fmt::print("{:<{}}  {}\n", "alias", w, "type");
            for (const auto& a : all)
              fmt::print("{:<{}}  {}{}\n", a.alias, w, a.type, a.builtin ? "" : "  (user)");
          }
        }
        return 0;
      };
    }};

}  // namespace
