// placekb4pl: the foreign half of library(placekb). prolog/placekb.pl documents the
// predicates; SPEC §6 is the contract. One file per concern, over the helpers of
// pl_support.h:
//   store4pl.cpp    store handles, the current store, per-thread connections (store4pl.h)
//   ingest4pl.cpp   placekb_ingest/2
//   knowrob4pl.cpp  the KnowRob / knowrob_robcog queries over episodes, events and
//                   objects (ep_inst ... supported_by), and the argument readers that the
//                   KnowRob files share (knowrob4pl.h)
//   knowrob_rdf4pl.cpp    owl_subclass_of/2, placekb_rdf/3's triples, the ontologies
//   knowrob_join4pl.cpp   conjunctions of KnowRob predicates as one SQL join
//   knowrob_poses4pl.cpp  actor_pose/4, actor_traj/6, placement/6
//   learn4pl.cpp    placekb_learn/1, placement_component/7, placement_relation/5
//   costmap4pl.cpp  placement_costmap/3, symbolic_location/3, costmap sampling and values
//   arrangement4pl.cpp  object_footprint/2, placement_seat/3, placement_order/2
// This file is the entry point that use_foreign_library(foreign(placekb4pl)) calls.
#include "prolog/pl_install.h"
#include "prolog/pl_support.h"

namespace placekb::pl {

void register_predicates(std::initializer_list<ForeignPredicate> predicates) {
  for (const auto& p : predicates) {
    PL_register_foreign_in_module("placekb", p.name, static_cast<int>(p.arity),
                                  reinterpret_cast<pl_function_t>(p.function), p.flags);
    if (p.shown) name_errors_as(p.name, p.arity, p.shown, p.shown_arity);
  }
}

}  // namespace placekb::pl

extern "C" install_t install_placekb4pl() {
  using namespace placekb::pl;
  install_store();
  install_ingest();
  install_knowrob();
  install_knowrob_rdf();
  install_knowrob_join();
  install_knowrob_poses();
  install_learn();
  install_costmap();
  install_arrangement();
}
