// `placekb alias add ALIAS TYPE | remove ALIAS [TYPE] | list [--json]`: the table that
// maps CRAM names (bowl, BOWL) to VR types (SPEC §6). Aliases match case-insensitively.
#include <fmt/format.h>

#include "cli/command.h"
#include "cli/json.h"
#include "db/aliases.h"
#include "db/store.h"

namespace {

using placekb::cli::json_string;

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
