// `placekb ontology list | remove NAME`: the class hierarchies that `placekb ingest` stored
// from OWL files without an experiment (SPEC §9). Removing one changes which subclasses a
// bound type argument matches; the episodes stay.
#include <fmt/format.h>

#include "cli/command.h"
#include "cli/json.h"
#include "db/ontology.h"
#include "db/store.h"

namespace {

const placekb::cli::Registrar reg{
    "ontology", "List or remove ingested ontologies (class hierarchies)", [](CLI::App& sub) {
      auto name = std::make_shared<std::string>();
      auto json = std::make_shared<bool>(false);
      sub.require_subcommand(1);
      auto* ls = sub.add_subcommand("list", "List ontologies: file, classes, subclass edges");
      auto* rm = sub.add_subcommand("remove", "Remove the ontology of file name NAME");
      ls->add_flag("--json", *json, "Write JSON");
      rm->add_option("NAME", *name, "The file name it was ingested from (knowrob.owl)")->required();
      for (auto* c : {ls, rm}) c->fallthrough();
      return [name, json, ls, rm](const placekb::cli::Context& ctx) {
        auto store = placekb::cli::open_store(
            ctx.db_path, rm->parsed() ? placekb::cli::Access::Write : placekb::cli::Access::Read);
        if (rm->parsed()) {
          placekb::db::remove_ontology(store, *name);
          fmt::print("removed ontology {}\n", *name);
        } else if (ls->parsed()) {
          auto all = placekb::db::list_ontologies(store);
          if (*json) {
            using placekb::cli::json_string;
            fmt::print("[");
            for (size_t i = 0; i < all.size(); ++i) {
              const auto& o = all[i];
              fmt::print(
                  "{}{{\"name\":{},\"classes\":{},\"subclass_edges\":{},\"triples\":{},"
                  "\"path\":{},\"ingested_at\":{}}}",
                  i ? "," : "", json_string(o.name), o.classes, o.edges, o.triples,
                  json_string(o.path), json_string(o.ingested_at));
            }
            fmt::print("]\n");
          } else {
            for (const auto& o : all) {
              fmt::print("{}: {} classes, {} subclass edges, {} triples ({}, {})\n", o.name,
                         o.classes, o.edges, o.triples, o.path, o.ingested_at);
            }
          }
        }
        return 0;
      };
    }};

}  // namespace
