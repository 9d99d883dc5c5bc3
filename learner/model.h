// Learned placement models as they are stored (tables models, model_components,
// model_relations) and read back by queries.
//
// A model belongs to one (Key, type, role). Its components are 2-D Gaussians over the
// placement position with a von Mises over yaw. Weights sum to 1 over a model's
// components; they are knowledge (the favourite seat), never dropped.
// This module owns those tables: learn() (learner/learn.h) writes models through it,
// costmaps and prolog/learn4pl.cpp read them through it.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "db/store.h"
#include "learner/gaussian.h"

namespace placekb::learner {

struct Key {
  std::string kitchen, human, context, table;
  auto operator<=>(const Key&) const = default;
};

enum class Role { Storage, Destination };
const char* role_name(Role r);        // "storage" / "destination"
Role parse_role(std::string_view s);  // throws Error(InvalidArgument)

// A fitted Gaussian (weight, mean, cov) with its index and its orientation.
struct Component : Gaussian {
  int index = 0;         // 0-based, stable within a fitted model
  double yaw_mu = 0;     // circular mean, (-pi, pi]
  double yaw_kappa = 0;  // von Mises concentration
  double yaw_var = 0;    // equivalent wrapped-normal variance, -2 ln(R)
  int n = 0;             // placements assigned
};

struct Model {
  int64_t pk = 0;
  Key key;
  std::string type;
  Role role = Role::Destination;
  std::string frame = "map";  // "map" or "surface"
  std::optional<std::string> surface;
  std::string criterion;  // "silhouette", "bic" or "fixed"
  int n = 0;
  std::optional<double> score, bic, log_likelihood;
  std::string fingerprint;
  std::optional<std::string> symbolic_location;
  std::vector<Component> components;
};

struct Relation {
  Key key;
  std::string type_a;
  int comp_a = 0;
  std::string type_b;
  int comp_b = 0;
  double distance = 0;  // between the two components' means
};

// Reading. nullopt / empty when nothing is stored.
std::optional<Model> load_model(const db::Store& store, const Key& key, const std::string& type,
                                Role role);
std::vector<Model> load_models(const db::Store& store);  // every model, by key/type/role
std::vector<Relation> load_relations(const db::Store& store, const Key& key,
                                     const std::string& type_a, const std::string& type_b);
std::vector<Key> stored_keys(const db::Store& store);  // keys that have at least one model
// Every relation, by key, type_a, comp_a, type_b.
std::vector<Relation> load_relations(const db::Store& store);

// Writing. Replaces the model of (key, type, role) with its components.
// REQUIRES: the caller holds a transaction when several writes must land together.
void save_model(const db::Store& store, Model& model);  // sets model.pk
void delete_model(const db::Store& store, const Key& key, const std::string& type, Role role);
void replace_relations(const db::Store& store, const Key& key,
                       const std::vector<Relation>& relations);

}  // namespace placekb::learner
