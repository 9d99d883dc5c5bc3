// What makes an individual of a RobCoG OWL log the episode itself (SPEC §1.2, §12): its
// class's local name ends in "Experiment" (knowrob:UnrealExperiment in the 2016 logs,
// knowrob:AmevaExperiment in USemLog's since 2020). The one definition: ingest tells an
// episode from an ontology by it, and the queries and the join leave these individuals
// out of an episode's events with it (knowrob_robcog's u_occurs lists subActions only).
#pragma once

#include <string_view>

namespace placekb::db {

constexpr std::string_view kExperimentSuffix = "Experiment";

// local: a class's local name, as events.type holds it.
constexpr bool is_experiment_class(std::string_view local) {
  return local.size() >= kExperimentSuffix.size() &&
         local.substr(local.size() - kExperimentSuffix.size()) == kExperimentSuffix;
}

// The same test in SQL, "col GLOB ?" with this bound (GLOB, unlike LIKE, is
// case-sensitive, as is_experiment_class is).
constexpr std::string_view kExperimentGlob = "*Experiment";

}  // namespace placekb::db
