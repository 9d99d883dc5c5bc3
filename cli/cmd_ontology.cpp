// `placekb ontology list | remove NAME`: the class hierarchies that `placekb ingest` stored
// from OWL files without an experiment (SPEC §9). Removing one changes which subclasses a
// bound type argument matches; the episodes stay.
#include <fmt/format.h>

#include "cli/command.h"
#include "db/ontology.h"
#include "db/store.h"

namespace {

const placekb::cli::Registrar reg{
    "ontology", "List or remove ingested ontologies (class hierarchies)", [](CLI::App& sub) {
      auto name = std::make_shared<std::string>();
      sub.require_subcommand(1);
      auto* ls = sub.add_subcommand("list", "List ontologies: file, classes, subclass edges");
      auto* rm = sub.add_subcommand("remove", "Remove the ontology of file name NAME");
      rm->add_option("NAME", *name, "The file name it was ingested from (knowrob.owl)")->required();
      for (auto* c : {ls, rm}) c->fallthrough();
      return [name, ls, rm](const placekb::cli::Context& ctx) {
        auto store = placekb::cli::open_store(
            ctx.db_path, rm->parsed() ? placekb::cli::Access::Write : placekb::cli::Access::Read);
        if (rm->parsed()) {
          placekb::db::remove_ontology(store, *name);
          fmt::print("removed ontology {}\n", *name);
        } else if (ls->parsed()) {
          for (const auto& o : placekb::db::list_ontologies(store)) {
            fmt::print("{}: {} classes, {} subclass edges, {} triples ({}, {})\n", o.name,
                       o.classes, o.edges, o.triples, o.path, o.ingested_at);
          }
        }
        return 0;
      };
    }};

}  // namespace
