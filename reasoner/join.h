// One SQL join for a conjunction of KnowRob predicates (SPEC §9, issue 13's speed
// target): `u_occurs(E, Ev, S, T), event_type(Ev, knowrob:'GraspingSomething'),
// acted_on(Ev, knowrob:'Bowl')` run goal by goal costs one statement per solution of the
// goal before; as one join it is one statement. The Prolog layer compiles such
// conjunctions (goal expansion in placekb.pl) and hands the goals here with their
// arguments classified: a variable (same id = same variable) or a bound value.
//
// The goals and what they mean in the join, each as its own predicate answers it:
// - Occurs: u_occurs/4 (episode, event, start, end) or u_occurs/5 (episode, event, type,
//   start, end): one events row (the experiment individuals left out).
// - EventType: event_type/2 and obj_type/2 on an event of an earlier Occurs: its type
//   matches (TypeRef; a variable type gets the event's asserted type).
// - ActedOn: acted_on/2 on an event of an earlier Occurs with a bound type: some
//   objectActedOn entity is of that type (one answer, where acted_on/2 gives one per
//   distinct matching class).
// - ObjectActedOn: object_acted_on/2 on an event of an earlier Occurs: one row per
//   objectActedOn entity.
// - Compare: X op Y over times of earlier goals or numbers (op: < =< > >= =:=).
// Rows come in the order the conjunction would give them: by the first Occurs' (episode,
// start, event), then the next one's, and so on.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "reasoner/query.h"

namespace placekb::reasoner {

struct JoinTerm {
  int var = -1;  // >= 0: an unbound variable
  std::optional<std::string> text{};
  std::optional<double> number{};
  std::optional<TypeRef> type{};
};

struct JoinGoal {
  enum class Kind { Occurs, EventType, ActedOn, ObjectActedOn, Compare } kind = Kind::Occurs;
  std::vector<JoinTerm> args;
  std::string op;  // Compare only
};

class JoinCursor : public Cursor {
 public:
  enum class Out { Text, Real };
  struct Output {
    int var;
    int column;
    Out kind;
  };
  // Throws Error(InvalidArgument) when the goals do not form a join (an EventType whose
  // event is no earlier Occurs' event, a Compare over an unknown variable, ...).
  JoinCursor(Session& s, const std::vector<JoinGoal>& goals);
  const std::vector<Output>& outputs() const { return outputs_; }
  std::string_view text(int column) const { return st().text_view(column); }
  std::optional<double> real(int column) const { return st().opt_real(column); }
  struct Built;  // the SQL, its values and the outputs (join.cpp)

 private:
  JoinCursor(Session& s, Built b);
  std::vector<Output> outputs_;
};

}  // namespace placekb::reasoner
