// '$placekb_join'/1: a conjunction of KnowRob predicates run as one SQL join
// (reasoner/join.h). prolog/placekb.pl's goal expansion decides which conjunctions
// qualify; this file reads the goals' bound arguments as the single predicates would
// (prolog/knowrob4pl.h) and unifies the join's columns with the goals' variables.
#include <fmt/format.h>

#include <string>
#include <utility>
#include <vector>

#include "prolog/knowrob4pl.h"
#include "prolog/pl_install.h"
#include "prolog/pl_support.h"
#include "prolog/store4pl.h"
#include "reasoner/join.h"

namespace placekb::pl {

namespace {

using namespace knowrob;

// '$placekb_join'(+Goals): a conjunction of KnowRob predicates as one SQL join
// (reasoner/join.h); placekb.pl's goal expansion decides which conjunctions qualify.
struct JoinHeld {
  std::shared_ptr<Connection> conn;
  std::optional<reasoner::JoinCursor> cursor;
  std::vector<std::pair<int, int>> var_pos;  // by variable id: (goal, argument) of its first use
  AtomCache cache;
  bool next() { return cursor->next(); }
};

reasoner::JoinGoal::Kind join_kind(atom_t name, size_t arity, std::string& op) {
  using K = reasoner::JoinGoal::Kind;
  const char* n = PL_atom_chars(name);
  std::string_view v(n ? n : "");
  if (v == "u_occurs" && (arity == 4 || arity == 5)) return K::Occurs;
  if ((v == "event_type" || v == "obj_type") && arity == 2) return K::EventType;
  if (v == "acted_on" && arity == 2) return K::ActedOn;
  if ((v == "object_acted_on" || v == "u_acted_on") && arity == 2) return K::ObjectActedOn;
  if (arity == 2 && (v == "<" || v == "=<" || v == ">" || v == ">=" || v == "=:=" || v == "=\\=")) {
    op.assign(v);
    return K::Compare;
  }
  throw Error(Error::Kind::InvalidArgument,
              fmt::format("not a placekb join goal: {}/{}", v, arity));
}

// What argument i of a goal of kind k holds when it is bound.
enum class ArgKind { Name, Type, Time, Number };
ArgKind join_arg_kind(reasoner::JoinGoal::Kind k, size_t arity, size_t i) {
  using K = reasoner::JoinGoal::Kind;
  switch (k) {
    case K::Occurs:
      if (i < 2) return ArgKind::Name;
      if (arity == 5 && i == 2) return ArgKind::Type;
      return ArgKind::Time;
    case K::EventType:
    case K::ActedOn:
      return i == 0 ? ArgKind::Name : ArgKind::Type;
    case K::ObjectActedOn:
      return ArgKind::Name;
    case K::Compare:
      return ArgKind::Number;
  }
  return ArgKind::Name;
}

foreign_t pl_join(term_t a0, int, control_t ctx) {
  return nondet<JoinHeld>(
      ctx,
      [&] {
        auto h = std::make_unique<JoinHeld>();
        h->conn = connection();
        std::vector<reasoner::JoinGoal> goals;
        std::vector<term_t> vars;  // the distinct unbound variables, by id
        int gi = 0;
        for_each_element(a0, [&](term_t goal) {
          atom_t name = 0;
          size_t arity = 0;
          if (!PL_get_name_arity(goal, &name, &arity)) throw_type_error("callable", goal);
          reasoner::JoinGoal g;
          g.kind = join_kind(name, arity, g.op);
          for (size_t i = 0; i < arity; ++i) {
            term_t arg = PL_new_term_ref();
            _PL_get_arg(i + 1, goal, arg);
            reasoner::JoinTerm t;
            if (PL_is_variable(arg)) {
              size_t id = 0;
              while (id < vars.size() && PL_compare(vars[id], arg) != 0) ++id;
              if (id == vars.size()) {
                vars.push_back(arg);
                h->var_pos.emplace_back(gi, static_cast<int>(i));
              }
              t.var = static_cast<int>(id);
            } else {
              switch (join_arg_kind(g.kind, arity, i)) {
                case ArgKind::Name:
                  t.text = get_name(arg);
                  break;
                case ArgKind::Type:
                  t.type = get_class(h->conn->store, arg);
                  break;
                case ArgKind::Time:
                  t.number = get_time(arg);
                  break;
                case ArgKind::Number:
                  t.number = get_number(arg);
                  break;
              }
            }
            g.args.push_back(std::move(t));
          }
          goals.push_back(std::move(g));
          ++gi;
        });
        h->cursor.emplace(h->conn->session, goals);
        return h;
      },
      [&](JoinHeld& h) {
        // The variables' term references, found again from their first positions.
        term_t list = PL_copy_term_ref(a0);
        term_t head = PL_new_term_ref();
        std::vector<term_t> goal_refs;
        while (PL_get_list(list, head, list)) goal_refs.push_back(PL_copy_term_ref(head));
        term_t arg = PL_new_term_ref();
        for (const auto& o : h.cursor->outputs()) {
          const auto& [g, i] = h.var_pos[static_cast<size_t>(o.var)];
          _PL_get_arg(static_cast<size_t>(i) + 1, goal_refs[static_cast<size_t>(g)], arg);
          bool ok = o.kind == reasoner::JoinCursor::Out::Text
                        ? (o.column == 0 ? h.cache.unify(arg, h.cursor->text(o.column))
                                         : unify_atom(arg, h.cursor->text(o.column)))
                        : unify_opt_float(arg, h.cursor->real(o.column));
          if (!ok) return false;
        }
        return true;
      });
}

}  // namespace

void install_knowrob_join() {
  register_predicates({
      {"$placekb_join", 1, pl_join, kNondet},
  });
}

}  // namespace placekb::pl
