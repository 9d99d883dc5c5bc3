#include "learner/model.h"

#include <fmt/format.h>

namespace placekb::learner {

const char* role_name(Role r) {
  return r == Role::Storage ? "storage" : "destination";
}

Role parse_role(std::string_view s) {
  if (s == "storage") return Role::Storage;
  if (s == "destination") return Role::Destination;
  throw Error(Error::Kind::InvalidArgument,
              fmt::format("role must be storage or destination, not '{}'", s));
}

namespace {

constexpr std::string_view kModelColumns =
    "pk, kitchen, human, context, table_name, type, role, frame, surface, criterion, n, "
    "score, bic, log_likelihood, fingerprint, symbolic_location";

Model read_model_row(const db::Statement& st) {
  Model m;
  m.pk = st.int64(0);
  m.key = {st.text(1), st.text(2), st.text(3), st.text(4)};
  m.type = st.text(5);
  m.role = parse_role(st.text_view(6));
  m.frame = st.text(7);
  m.surface = st.opt_text(8);
  m.criterion = st.text(9);
  m.n = static_cast<int>(st.int64(10));
  m.score = st.opt_real(11);
  m.bic = st.opt_real(12);
  m.log_likelihood = st.opt_real(13);
  m.fingerprint = st.text(14);
  m.symbolic_location = st.opt_text(15);
  return m;
}

void load_components(const db::Store& store, Model& m) {
  auto lease = store.cached(
      "SELECT idx, weight, mean_x, mean_y, cov_xx, cov_xy, cov_yy, yaw_mu, yaw_kappa, yaw_var, n "
      "FROM model_components WHERE model_pk = ? ORDER BY idx");
  db::Statement& st = *lease;
  st.bind(1, m.pk);
  while (st.step()) {
    Component c;
    c.index = static_cast<int>(st.int64(0));
    c.weight = st.real(1);
    c.mean = {st.real(2), st.real(3)};
    c.cov << st.real(4), st.real(5), st.real(5), st.real(6);
    c.yaw_mu = st.real(7);
    c.yaw_kappa = st.real(8);
    c.yaw_var = st.real(9);
    c.n = static_cast<int>(st.int64(10));
    m.components.push_back(c);
  }
}

}  // namespace

std::optional<Model> load_model(const db::Store& store, const Key& key, const std::string& type,
                                Role role) {
  auto st = store.prepare(fmt::format(
      "SELECT {} FROM models WHERE kitchen=? AND human=? AND context=? AND table_name=? "
      "AND type=? AND role=?",
      kModelColumns));
  st.bind_all(key.kitchen, key.human, key.context, key.table, type, std::string(role_name(role)));
  if (!st.step()) return std::nullopt;
  Model m = read_model_row(st);
  load_components(store, m);
  return m;
}

std::vector<Model> load_models(const db::Store& store) {
  auto st = store.prepare(
      fmt::format("SELECT {} FROM models ORDER BY kitchen, human, context, table_name, type, role",
                  kModelColumns));
  std::vector<Model> out;
  while (st.step()) out.push_back(read_model_row(st));
  for (auto& m : out) load_components(store, m);
  return out;
}

std::vector<Relation> load_relations(const db::Store& store, const Key& key,
                                     const std::string& type_a, const std::string& type_b) {
  auto st = store.prepare(
      "SELECT comp_a, comp_b, distance FROM model_relations WHERE kitchen=? AND human=? "
      "AND context=? AND table_name=? AND type_a=? AND type_b=? ORDER BY comp_a");
  st.bind_all(key.kitchen, key.human, key.context, key.table, type_a, type_b);
  std::vector<Relation> out;
  while (st.step()) {
    out.push_back({key, type_a, static_cast<int>(st.int64(0)), type_b,
                   static_cast<int>(st.int64(1)), st.real(2)});
  }
  return out;
}

std::vector<Relation> load_relations(const db::Store& store) {
  auto st = store.prepare(
      "SELECT kitchen, human, context, table_name, type_a, comp_a, type_b, comp_b, distance "
      "FROM model_relations ORDER BY kitchen, human, context, table_name, type_a, comp_a, type_b");
  std::vector<Relation> out;
  while (st.step()) {
    out.push_back({{st.text(0), st.text(1), st.text(2), st.text(3)},
                   st.text(4),
                   static_cast<int>(st.int64(5)),
                   st.text(6),
                   static_cast<int>(st.int64(7)),
                   st.real(8)});
  }
  return out;
}

std::vector<Key> stored_keys(const db::Store& store) {
  auto st = store.prepare(
      "SELECT DISTINCT kitchen, human, context, table_name FROM models "
      "ORDER BY kitchen, human, context, table_name");
  std::vector<Key> out;
  while (st.step()) out.push_back({st.text(0), st.text(1), st.text(2), st.text(3)});
  return out;
}

void delete_model(const db::Store& store, const Key& key, const std::string& type, Role role) {
  auto st = store.cached(
      "DELETE FROM models WHERE kitchen=? AND human=? AND context=? AND table_name=? AND type=? "
      "AND role=?");
  st->bind_all(key.kitchen, key.human, key.context, key.table, type, std::string(role_name(role)));
  st->run();
}

void save_model(const db::Store& store, Model& m) {
  delete_model(store, m.key, m.type, m.role);
  auto ins = store.cached(
      "INSERT INTO models(kitchen, human, context, table_name, type, role, frame, surface, "
      "criterion, n, k, score, bic, log_likelihood, fingerprint, symbolic_location) "
      "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  ins->bind_all(m.key.kitchen, m.key.human, m.key.context, m.key.table, m.type,
                std::string(role_name(m.role)), m.frame, m.surface, m.criterion,
                static_cast<int64_t>(m.n), static_cast<int64_t>(m.components.size()), m.score,
                m.bic, m.log_likelihood, m.fingerprint, m.symbolic_location);
  ins->run();
  m.pk = store.last_insert_rowid();
  auto comp = store.cached(
      "INSERT INTO model_components(model_pk, idx, weight, mean_x, mean_y, cov_xx, cov_xy, "
      "cov_yy, yaw_mu, yaw_kappa, yaw_var, n) VALUES (?,?,?,?,?,?,?,?,?,?,?,?)");
  for (const auto& c : m.components) {
    comp->bind_all(m.pk, static_cast<int64_t>(c.index), c.weight, c.mean.x(), c.mean.y(),
                   c.cov(0, 0), c.cov(0, 1), c.cov(1, 1), c.yaw_mu, c.yaw_kappa, c.yaw_var,
                   static_cast<int64_t>(c.n));
    comp->run();
  }
}

void replace_relations(const db::Store& store, const Key& key,
                       const std::vector<Relation>& relations) {
  auto del = store.cached(
      "DELETE FROM model_relations WHERE kitchen=? AND human=? AND context=? AND table_name=?");
  del->bind_all(key.kitchen, key.human, key.context, key.table);
  del->run();
  auto ins = store.cached(
      "INSERT INTO model_relations(kitchen, human, context, table_name, type_a, comp_a, type_b, "
      "comp_b, distance) VALUES (?,?,?,?,?,?,?,?,?)");
  for (const auto& r : relations) {
    ins->bind_all(key.kitchen, key.human, key.context, key.table, r.type_a,
                  static_cast<int64_t>(r.comp_a), r.type_b, static_cast<int64_t>(r.comp_b),
                  r.distance);
    ins->run();
  }
}

}  // namespace placekb::learner
