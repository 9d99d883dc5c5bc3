// Registration of the foreign predicates. Each foreign file registers its own predicates
// in module placekb with its install_xxx(); install_placekb4pl() (prolog/placekb4pl.cpp),
// which use_foreign_library/1 calls, calls them all. prolog/placekb.pl exports them.
#pragma once

#include <SWI-Prolog.h>

#include <cstddef>
#include <initializer_list>

namespace placekb::pl {

void install_store();          // store4pl.cpp: handles, current store, statistics
void install_ingest();         // ingest4pl.cpp: placekb_ingest/2
void install_knowrob();        // knowrob4pl.cpp: KnowRob queries over episodes, events, objects
void install_knowrob_rdf();    // knowrob_rdf4pl.cpp: owl_subclass_of/2, triples, ontologies
void install_knowrob_join();   // knowrob_join4pl.cpp: conjunctions as one SQL join
void install_knowrob_poses();  // knowrob_poses4pl.cpp: actor_pose/4, actor_traj/6, placement/6
void install_learn();          // learn4pl.cpp: placekb_learn/1, learned components and relations
void install_costmap();        // costmap4pl.cpp: placement queries, costmaps, sampling
void install_arrangement();    // arrangement4pl.cpp: footprints, seats, placing order

// Flags: every predicate takes its arguments as (term_t a0, int arity, control_t ctx).
inline constexpr int kDet = PL_FA_VARARGS;
inline constexpr int kNondet = PL_FA_VARARGS | PL_FA_NONDETERMINISTIC;

struct ForeignPredicate {
  const char* name;
  size_t arity;
  foreign_t (*function)(term_t, int, control_t);
  int flags;
  // For a helper behind a Prolog wrapper ('$placekb_ingest'/3 behind placekb_ingest/2):
  // the wrapper, which its errors name (name_errors_as, pl_support.h).
  const char* shown = nullptr;
  size_t shown_arity = 0;
};

// Registers each predicate in module placekb.
void register_predicates(std::initializer_list<ForeignPredicate> predicates);

}  // namespace placekb::pl
