// Options shared by `placekb costmap`, `locate` and `sample`: the key parts, the role,
// placed objects given as TYPE:X,Y, and the output of a costmap (JSON and text).
#pragma once

#include "cli/json.h"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <iterator>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "base/error.h"
#include "learner/arrangement.h"
#include "learner/costmap.h"
#include "learner/grid.h"
#include "learner/placement_query.h"

namespace placekb::cli {

struct KeyOptions {
  std::optional<std::string> kitchen, human, context, table;
  bool storage = false;

  void add(CLI::App& sub) {
    sub.add_option("--kitchen", kitchen, "Kitchen (default: the only one with models)");
    sub.add_option("--human", human, "Human (default: the only one with models)");
    sub.add_option("--context", context, "Context (default: the only one with models)");
    sub.add_option("--table", table, "Table (default: the only one with models)");
    sub.add_flag("--storage", storage, "Ask about the storage role instead of the destination");
  }
  learner::KeyFilter filter() const { return {kitchen, human, context, table}; }
  learner::Role role() const {
    return storage ? learner::Role::Storage : learner::Role::Destination;
  }
};

// One number of TYPE:X,Y[,YAW]; `what` names it in the message ("X", "Y", "YAW").
inline double parse_coordinate(const std::string& s, const std::string& whole, const char* what) {
  double v = 0;
  const char* b = s.data();
  const char* e = b + s.size();
  auto [p, ec] = std::from_chars(b, e, v);
  // from_chars reads "inf" and "nan" as numbers: those are not coordinates either.
  if (ec != std::errc() || p != e || s.empty() || !std::isfinite(v))
    throw Error(Error::Kind::Usage,
                fmt::format("--placed {}: {} is '{}', expected a finite number{} "
                            "(TYPE:X,Y[,YAW], metres and radians)",
                            whole, what, s, std::string_view(what) == "YAW" ? " of radians" : ""));
  return v;
}

// "BowlLarge:-0.75,1.06" -> {BowlLarge, -0.75, 1.06}; "SpoonSoup:-0.6,1.2,1.57" also
// gives the yaw (the thesis model ignores it). Error(Usage) when malformed or not finite.
inline learner::PlacedInput parse_placed(const std::string& s) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0)
    throw Error(Error::Kind::Usage, fmt::format("--placed {}: expected TYPE:X,Y[,YAW]", s));
  std::string xy = s.substr(colon + 1);
  const auto comma = xy.find(',');
  if (comma == std::string::npos)
    throw Error(Error::Kind::Usage, fmt::format("--placed {}: expected TYPE:X,Y[,YAW]", s));
  std::optional<double> w;
  if (const auto second = xy.find(',', comma + 1); second != std::string::npos) {
    w = parse_coordinate(xy.substr(second + 1), s, "YAW");
    xy = xy.substr(0, second);
  }
  return {s.substr(0, colon), parse_coordinate(xy.substr(0, comma), s, "X"),
          parse_coordinate(xy.substr(comma + 1), s, "Y"), w};
}

// --placed TYPE:X,Y[,YAW], repeatable. One value per occurrence, so the option does not
// swallow the positional TYPE after it (`costmap --placed bowl:-0.75,1.06 spoon`).
inline void add_placed_option(CLI::App& sub, std::vector<std::string>& placed) {
  sub.add_option("--placed", placed,
                 "An object already placed, TYPE:X,Y[,YAW] (repeatable; X, Y in metres, YAW in "
                 "radians, used by the arrangement model; the thesis model ignores it)")
      ->allow_extra_args(false)
      ->type_name("TYPE:X,Y[,YAW]");
}

inline std::vector<learner::PlacedInput> parse_placed(const std::vector<std::string>& v) {
  std::vector<learner::PlacedInput> out;
  for (const auto& s : v) out.push_back(parse_placed(s));
  return out;
}

// --model thesis|arrangement (default: arrangement where it is learned for the key and
// the type, SPEC §8).
struct ModelOption {
  std::string model = "auto";
  learner::ModelChoice choice() const { return learner::parse_model_choice(model); }
  void add(CLI::App& sub) {
    sub.add_option("--model", model,
                   "thesis (SPEC 5) or arrangement (SPEC 8; the default once learned)")
        ->check(CLI::IsMember({"auto", "thesis", "arrangement"}));
  }
};

inline std::string json_footprint(const learner::Footprint& f) {
  if (f.shape == learner::Footprint::Shape::Circle)
    return fmt::format(R"({{"shape":"circle","diameter":{}}})", f.length);
  return fmt::format(R"({{"shape":"box","length":{},"width":{}}})", f.length, f.width);
}

// Which VR type the queried name stood for: "GlassRound", or "cup -> GlassRound (the one of
// Cup, GlassRound with the most placements)".
inline std::string resolution_text(const learner::TypeResolution& r) {
  if (r.requested == r.type) return r.type;
  std::string out = fmt::format("{} -> {}", r.requested, r.type);
  if (r.candidates.size() > 1) {
    std::string list;
    for (const auto& c : r.candidates) list += (list.empty() ? "" : ", ") + c;
    out += fmt::format(" (the one of {} with the most placements)", list);
  }
  return out;
}

// "requested":"cup","candidates":["Cup","GlassRound"] (to follow a "type" member).
inline std::string json_resolution(const learner::TypeResolution& r) {
  std::string out = fmt::format(R"("requested":{},"candidates":[)", json_string(r.requested));
  for (size_t i = 0; i < r.candidates.size(); ++i)
    out += (i ? "," : "") + json_string(r.candidates[i]);
  return out + "]";
}

inline std::string json_key(const learner::Key& k) {
  return fmt::format(R"({{"kitchen":{},"human":{},"context":{},"table":{}}})",
                     json_string(k.kitchen), json_string(k.human), json_string(k.context),
                     json_string(k.table));
}

inline std::string json_component(const learner::Component& c) {
  return fmt::format(
      R"({{"index":{},"weight":{},"mean":[{},{}],"cov":[{},{},{}],"yaw":{{"mu":{},"kappa":{},"var":{}}},"n":{}}})",
      c.index, c.weight, c.mean.x(), c.mean.y(), c.cov(0, 0), c.cov(0, 1), c.cov(1, 1), c.yaw_mu,
      c.yaw_kappa, c.yaw_var, c.n);
}

inline std::string json_placed(const learner::PlacedInput& p) {
  return fmt::format(R"({{"type":{},"x":{},"y":{},"yaw":{}}})", json_string(p.type), p.x, p.y,
                     p.yaw ? fmt::format("{}", *p.yaw) : "null");
}

// The whole answer of either model; grid is omitted (null) when not given. The
// arrangement's answer adds "footprint", "keepout" and "seats" (per component), and its
// placed objects carry the "seat" that explains them where the thesis's carry the
// component they "cover".
inline std::string json_answer(const learner::PlacementAnswer& a, const learner::Grid* grid) {
  const bool arr = a.model == learner::AnsweringModel::Arrangement;
  std::string out = fmt::format(
      R"({{"type":{},{},"key":{},"role":"{}","model":"{}","surface":{},"rule":{},"anchor":{},)",
      json_string(a.type), json_resolution(a.resolution), json_key(a.key),
      learner::role_name(a.role), learner::model_name(a.model),
      a.surface ? json_string(*a.surface) : "null", json_string(a.rule),
      a.anchor.empty() ? "null" : json_string(a.anchor));
  out += "\"placed\":[";
  for (size_t i = 0; i < a.placed.size(); ++i) {
    const auto& p = a.placed[i];
    std::string s = json_placed({p.type, p.x, p.y, p.yaw});
    s.pop_back();
    out += fmt::format(R"({}{},"{}":{}}})", i ? "," : "", s, arr ? "seat" : "covers", p.covers);
  }
  out += "],\"ignored\":[";
  for (size_t i = 0; i < a.ignored.size(); ++i) out += (i ? "," : "") + json_placed(a.ignored[i]);
  out += "],";
  if (a.has_keepout) {
    out += "\"footprint\":" + json_footprint(a.footprint) + ",\"keepout\":[";
    for (size_t i = 0; i < a.keepout.size(); ++i) {
      const auto& k = a.keepout[i];
      std::string s = json_placed({k.type, k.x, k.y, k.yaw});
      s.pop_back();
      out += fmt::format(R"({}{},"footprint":{}}})", i ? "," : "", s, json_footprint(k.footprint));
    }
    out += "],";
  }
  if (arr) {
    out += "\"seats\":[";
    for (size_t i = 0; i < a.seat_of.size(); ++i)
      out += fmt::format("{}{}", i ? "," : "", a.seat_of[i]);
    out += "],";
  }
  out += "\"components\":[";
  for (size_t i = 0; i < a.components.size(); ++i)
    out += (i ? "," : "") + json_component(a.components[i]);
  out += "],\"grid\":";
  if (!grid) {
    out += "null";
  } else {
    out += fmt::format(
        R"({{"origin":[{},{}],"resolution":{},"cols":{},"rows":{},"row0":"lowest y","values":[)",
        grid->origin_x, grid->origin_y, grid->resolution, grid->cols, grid->rows);
    for (int r = 0; r < grid->rows; ++r) {
      out += r ? ",[" : "[";
      for (int c = 0; c < grid->cols; ++c) {
        if (c) out += ',';
        out += fmt::format("{:.6g}", grid->at(r, c));
      }
      out += ']';
    }
    out += "]}";
  }
  return out + "}";
}

// The answer as `placekb costmap` prints it (and `placekb demo` shows it): the model, the
// resolved type, the rule, the placed and ignored objects, then the components as a table.
inline std::string answer_text(const learner::PlacementAnswer& a) {
  std::string out;
  auto put = std::back_inserter(out);
  const bool arr = a.model == learner::AnsweringModel::Arrangement;
  fmt::format_to(put, "{} ({}{}) on {}  [{}/{}/{}/{}]\n", a.type, learner::role_name(a.role),
                 arr ? ", arrangement model" : "", a.surface.value_or("?"), a.key.kitchen,
                 a.key.human, a.key.context, a.key.table);
  fmt::format_to(put, "type: {}\n", cli::resolution_text(a.resolution));
  fmt::format_to(put, "rule: {}{}\n", a.rule, a.anchor.empty() ? "" : " via " + a.anchor);
  for (const auto& p : a.placed) {
    if (!arr)
      fmt::format_to(put, "placed: {} at ({}, {}) covers component {}\n", p.type, p.x, p.y,
                     p.covers);
    else if (p.covers >= 0)
      fmt::format_to(put, "placed: {} at ({}, {}) at seat {}\n", p.type, p.x, p.y, p.covers);
    else
      fmt::format_to(put, "placed: {} at ({}, {}) on the table\n", p.type, p.x, p.y);
  }
  for (const auto& k : a.keepout)
    fmt::format_to(put, "keep-out: {} at ({}, {}{})\n", k.type, k.x, k.y,
                   k.yaw ? fmt::format(", yaw {}", *k.yaw) : "");
  if (arr) {
    for (const auto& p : a.ignored)
      fmt::format_to(put, "ignored: {} at ({}, {}) (no seat explains it)\n", p.type, p.x, p.y);
  } else {
    std::set<std::string> names;  // the thesis model ignores names without a model
    for (const auto& p : a.ignored) names.insert(p.type);
    for (const auto& n : names) fmt::format_to(put, "ignored: {} (no model)\n", n);
  }
  if (a.components.empty()) {
    fmt::format_to(put, "empty costmap: no {} is left\n", arr ? "seat" : "component");
    return out;
  }
  fmt::format_to(put, "{:>5} {}{:>7} {:>9} {:>9} {:>10} {:>10} {:>10} {:>7} {:>8}\n", "index",
                 arr ? fmt::format("{:>5} ", "seat") : "", "weight", "mean_x", "mean_y", "cov_xx",
                 "cov_xy", "cov_yy", "yaw_mu", "kappa");
  for (size_t i = 0; i < a.components.size(); ++i) {
    const auto& c = a.components[i];
    std::string seat;
    if (arr)
      seat = fmt::format("{:>5} ",
                         a.seat_of[i] < 0 ? std::string("table") : std::to_string(a.seat_of[i]));
    fmt::format_to(
        put, "{:>5} {}{:>7.4f} {:>9.4f} {:>9.4f} {:>10.3e} {:>10.3e} {:>10.3e} {:>7.3f} {:>8.2f}\n",
        c.index, seat, c.weight, c.mean.x(), c.mean.y(), c.cov(0, 0), c.cov(0, 1), c.cov(1, 1),
        c.yaw_mu, c.yaw_kappa);
  }
  return out;
}

}  // namespace placekb::cli
