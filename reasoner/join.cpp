#include "reasoner/join.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <map>
#include <utility>

#include "base/error.h"
#include "db/experiment.h"

namespace placekb::reasoner {

struct JoinCursor::Built {
  std::string sql;
  std::vector<Value> values;
  std::vector<Output> outputs;
};

namespace {

[[noreturn]] void not_a_join(const std::string& why) {
  throw Error(Error::Kind::InvalidArgument, "not a placekb join: " + why);
}

struct Builder {
  std::vector<std::string> select;  // column expressions
  std::string from;
  Cursor::Where where;
  std::vector<std::string> order;
  std::vector<JoinCursor::Output> outputs;
  // A variable's defining column expression, and for event variables the alias.
  std::map<int, std::string> var_col;
  std::map<int, std::string> episode_id;   // episode variable -> its episode_id column
  std::map<int, int> event_alias;          // event variable -> alias index
  std::map<std::string, int> event_const;  // bound event name -> alias index
  int aliases = 0;

  std::string output(int var, std::string expr, JoinCursor::Out kind) {
    var_col.emplace(var, expr);
    outputs.push_back({var, static_cast<int>(select.size()), kind});
    select.push_back(expr);
    return expr;
  }

  // Binds a term to a column: a bound value becomes a condition, a known variable a
  // join condition, a new variable an output.
  void term(const JoinTerm& t, const std::string& col, JoinCursor::Out kind) {
    if (t.var >= 0) {
      auto it = var_col.find(t.var);
      if (it != var_col.end()) {
        where.sql += fmt::format(" AND {} = {}", col, it->second);
      } else {
        output(t.var, col, kind);
      }
    } else if (t.number) {
      where.add(fmt::format("{} = ?", col), *t.number);
    } else if (t.text) {
      where.add(fmt::format("{} = ?", col), *t.text);
    } else {
      not_a_join("an argument of unexpected type");
    }
  }

  int alias_of_event(const JoinTerm& t) {
    if (t.var >= 0) {
      auto it = event_alias.find(t.var);
      if (it != event_alias.end()) return it->second;
    } else if (t.text) {
      auto it = event_const.find(*t.text);
      if (it != event_const.end()) return it->second;
    }
    not_a_join("the event is not one of an earlier u_occurs");
  }

  void occurs(const JoinGoal& g) {
    const bool typed = g.args.size() == 5;
    if (g.args.size() != 4 && !typed) not_a_join("u_occurs arity");
    const int a = aliases++;
    const std::string ev = fmt::format("e{}", a), ep = fmt::format("p{}", a);
    from += fmt::format("{}events {} JOIN episodes {} ON {}.id = {}.episode_id",
                        from.empty() ? "" : " JOIN ", ev, ep, ep, ev);
    where.add(fmt::format("{}.type NOT GLOB ?", ev), std::string(db::kExperimentGlob));
    const JoinTerm& e = g.args[0];
    if (e.var >= 0) {
      auto it = episode_id.find(e.var);
      if (it != episode_id.end()) {
        where.sql += fmt::format(" AND {}.episode_id = {}", ev, it->second);
      } else if (var_col.count(e.var)) {
        not_a_join("an episode variable used for something else");
      } else {
        output(e.var, ep + ".name", JoinCursor::Out::Text);
        episode_id.emplace(e.var, ev + ".episode_id");
      }
    } else if (e.text) {
      where.add_episode(ev + ".episode_id", *e.text);
    } else {
      not_a_join("an episode of unexpected type");
    }
    const JoinTerm& v = g.args[1];
    term(v, ev + ".name", JoinCursor::Out::Text);
    if (v.var >= 0) event_alias.emplace(v.var, a);
    if (v.text) event_const.emplace(*v.text, a);
    if (typed) type(g.args[2], a);
    term(g.args[typed ? 3 : 2], ev + ".start_time", JoinCursor::Out::Real);
    term(g.args[typed ? 4 : 3], ev + ".end_time", JoinCursor::Out::Real);
    order.push_back(fmt::format("{0}.episode_id, {0}.start_time, {0}.pk", ev));
  }

  void type(const JoinTerm& t, int a) {
    const std::string ev = fmt::format("e{}", a);
    if (t.type) {
      where.add_type(ev + ".type_iri", ev + ".type", *t.type);
    } else {
      term(t, ev + ".type", JoinCursor::Out::Text);
    }
  }

  void acted_on(const JoinGoal& g, bool by_object) {
    if (g.args.size() != 2) not_a_join("acted_on arity");
    const int a = alias_of_event(g.args[0]);
    if (by_object) {
      const int b = aliases++;
      const std::string p = fmt::format("q{}", b), en = fmt::format("n{}", b);
      from += fmt::format(
          " JOIN event_participants {0} ON {0}.event_pk = e{1}.pk AND {0}.role = 'objectActedOn'"
          " JOIN entities {2} ON {2}.pk = {0}.entity_pk",
          p, a, en);
      term(g.args[1], en + ".name", JoinCursor::Out::Text);
      order.push_back(fmt::format("{}.ord", p));
      return;
    }
    if (!g.args[1].type) not_a_join("acted_on without a bound type");
    Cursor::Where sub;
    sub.add_type("en.class_iri", "en.class", *g.args[1].type);
    where.sql += fmt::format(
        " AND EXISTS (SELECT 1 FROM event_participants pp JOIN entities en"
        " ON en.pk = pp.entity_pk WHERE pp.event_pk = e{}.pk AND pp.role = 'objectActedOn'{})",
        a, sub.sql);
    where.values.insert(where.values.end(), sub.values.begin(), sub.values.end());
  }

  std::string operand(const JoinTerm& t) {
    if (t.var >= 0) {
      auto it = var_col.find(t.var);
      if (it == var_col.end()) not_a_join("a comparison over an unknown variable");
      return it->second;
    }
    if (!t.number) not_a_join("a comparison over a non-number");
    where.values.emplace_back(*t.number);
    return "?";
  }

  void compare(const JoinGoal& g) {
    static const std::map<std::string, std::string> ops = {
        {"<", "<"}, {"=<", "<="}, {">", ">"}, {">=", ">="}, {"=:=", "="}, {"=\\=", "<>"}};
    auto op = ops.find(g.op);
    if (op == ops.end() || g.args.size() != 2) not_a_join("comparison " + g.op);
    // Values of the left operand's placeholder go first: build both, then append.
    std::string lhs = operand(g.args[0]);
    std::string rhs = operand(g.args[1]);
    where.sql += fmt::format(" AND {} {} {}", lhs, op->second, rhs);
  }
};

JoinCursor::Built build(const std::vector<JoinGoal>& goals) {
  Builder b;
  for (const JoinGoal& g : goals) {
    switch (g.kind) {
      case JoinGoal::Kind::Occurs:
        b.occurs(g);
        break;
      case JoinGoal::Kind::EventType:
        if (g.args.size() != 2) not_a_join("event_type arity");
        b.type(g.args[1], b.alias_of_event(g.args[0]));
        break;
      case JoinGoal::Kind::ActedOn:
        b.acted_on(g, false);
        break;
      case JoinGoal::Kind::ObjectActedOn:
        b.acted_on(g, true);
        break;
      case JoinGoal::Kind::Compare:
        b.compare(g);
        break;
    }
  }
  if (b.aliases == 0) not_a_join("no u_occurs");
  if (b.select.empty()) b.select.push_back("1");
  JoinCursor::Built out;
  out.sql = fmt::format("SELECT {} FROM {} WHERE 1{} ORDER BY {}", fmt::join(b.select, ", "),
                        b.from, b.where.sql, fmt::join(b.order, ", "));
  out.values = std::move(b.where.values);
  out.outputs = std::move(b.outputs);
  return out;
}

}  // namespace

JoinCursor::JoinCursor(Session& s, const std::vector<JoinGoal>& goals)
    : JoinCursor(s, build(goals)) {}

JoinCursor::JoinCursor(Session& s, Built b)
    : Cursor(s, b.sql, b.values), outputs_(std::move(b.outputs)) {}

}  // namespace placekb::reasoner
