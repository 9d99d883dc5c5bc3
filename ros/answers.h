// The answers of placekb-ros (SPEC §10), without ROS: the two services of the
// costmap_learning node, GetCostmap and GetSymbolicLocation, as plain structs, answered
// from a placekb store through the placement query (learner::PlacementEngine).
// learning_vr.cpp copies these to and from the generated message types;
// bench_inprocess.cpp times them alone.
//
// Where the reference node and SPEC §5 differ, this answers as the reference does:
// - `weights` are the learned weights of the returned components, not renormalised;
// - nothing left fails the call with "no costmap left for TYPE";
// - a key field naming no stored value falls back to the only stored value (logged), and
//   fails listing the values when there are several;
// - `location` equal to the type's storage location (exactly, as the reference compares)
//   asks for the storage costmap, which ignores the placed objects; any other location
//   asks for the destination costmap;
// - the box of a component is square, centred on its mean, of side 7 * 2 * sqrt of the
//   largest eigenvalue of its covariance, z = 0.
// `angles` are the von Mises circular mean and its wrapped-normal variance.
// With ~model arrangement a destination answer is the arrangement costmap (SPEC §8) of
// the placed objects (positions only: the service carries no yaw), its weights the
// costmap's own (they sum to 1; the arrangement has no fixed component list to take
// learned weights from), and a type without an arrangement model gets the thesis
// answer (logged once).
// Every failure is a placekb::Error whose message is what the client sees.
//
// This header is C++17 and names no core header: roscpp 1.15's serialization does not
// compile as C++20 (std::allocator::rebind), so learning_vr.cpp is built as C++17 and
// reaches the store only through this interface.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace placekb::ros_node {

struct CostmapRequest {
  std::string object_type;
  std::vector<double> placed_x, placed_y;
  std::vector<std::string> placed_types;
  std::string context, name, kitchen, table_id, location;
};

struct CostmapResponse {
  std::vector<double> means, covs, weights;
  std::vector<std::array<double, 3>> bottom_lefts;  // bottem_lefts: x, y, z
  std::vector<double> widths, heights, angles;
};

struct SymbolicLocationRequest {
  std::string object_type, context, name, kitchen, table_id;
  bool storage = false;
};

enum class LogLevel { Info, Warn };
using Logger = std::function<void(LogLevel, const std::string&)>;

// The node's model option (`~model`): "thesis" (SPEC §5, the default) or "arrangement"
// (SPEC §8: destination costmaps from the arrangement model, conditioned on the placed
// objects; storage costmaps, and types the arrangement has no model of, stay the
// thesis's). Anything else is Error(InvalidArgument) saying so.
void check_model_option(const std::string& model);

// The reference's box side for a covariance [[a, b], [b, d]]: 14 * sqrt(largest eigenvalue).
double box_side(double a, double b, double d);

// Answers both services from one store, opened read-only (SQLite mode=ro) by open(), so
// that a store relearned meanwhile is seen from the next call. Not thread-safe (like
// the engine): the node serves its callbacks from one thread.
class Answerer {
 public:
  // Error(NotFound) when the file does not exist; never creates one. model: as
  // check_model_option takes it.
  static std::unique_ptr<Answerer> open(const std::string& path, Logger log,
                                        const std::string& model = "thesis");
  ~Answerer();
  Answerer(const Answerer&) = delete;
  Answerer& operator=(const Answerer&) = delete;

  CostmapResponse costmap(const CostmapRequest& req);
  std::string symbolic_location(const SymbolicLocationRequest& req);

  struct Impl;

 private:
  explicit Answerer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace placekb::ros_node
