// placekb-ros: the ROS 1 node that stands in for the thesis's costmap_learning node
// (SPEC §10). Node `learning_vr`, services `get_costmap` (costmap_learning/GetCostmap)
// and `get_symbolic_location` (costmap_learning/GetSymbolicLocation), relative names as
// in the reference, so they resolve to /get_costmap and /get_symbolic_location. The
// answers come from a placekb store opened read-only (ros/answers.h).
//
//   placekb-ros [--db FILE] [--model thesis|arrangement] [ROS remappings such as __name:=other]
//
// The store is --db, else the private param ~db, else $PLACEKB_DB, else ./placekb.db;
// ~model (or --model) defaults to thesis. A failing request fails that call with the
// error message (the client sees it) and the node serves on.
#include <costmap_learning/GetCostmap.h>
#include <costmap_learning/GetSymbolicLocation.h>
#include <fmt/format.h>
#include <ros/ros.h>

#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "ros/answers.h"

namespace {

using namespace placekb;

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const char* kUsage =
    "usage: placekb-ros [--db FILE] [--model thesis|arrangement] [ROS remappings]\n"
    "Serves get_costmap and get_symbolic_location (costmap_learning's services) from a\n"
    "placekb store, opened read-only. The store is --db, else ~db, else $PLACEKB_DB, else\n"
    "./placekb.db; ~model / --model defaults to thesis.\n";

struct Args {
  std::optional<std::string> db, model;
  bool help = false;
};

Args parse_args(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&](const char* name) -> std::optional<std::string> {
      const std::string flag = std::string("--") + name;
      if (s == flag) {
        if (i + 1 >= argc) throw UsageError(flag + " needs a value");
        return std::string(argv[++i]);
      }
      if (s.rfind(flag + "=", 0) == 0) return s.substr(flag.size() + 1);
      return std::nullopt;
    };
    if (s == "--help" || s == "-h") {
      a.help = true;
    } else if (auto v = value("db")) {
      a.db = *v;
    } else if (auto v2 = value("model")) {
      a.model = *v2;
    } else {
      throw UsageError(fmt::format("unknown argument '{}'\n{}", s, kUsage));
    }
  }
  return a;
}

// Runs one callback: every failure becomes the std::runtime_error whose message roscpp
// sends to the client, and is logged; nothing escapes otherwise.
template <typename F>
bool serve(const char* service, F&& f) {
  try {
    f();
    return true;
  } catch (const std::exception& e) {
    ROS_WARN("(%s) %s", service, e.what());
    throw std::runtime_error(e.what());
  } catch (...) {
    ROS_ERROR("(%s) unknown failure", service);
    throw std::runtime_error("placekb-ros: unknown failure");
  }
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "learning_vr");  // removes the ROS remapping arguments
  Args args;
  try {
    args = parse_args(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "placekb-ros: %s\n", e.what());
    return 2;
  }
  if (args.help) {
    std::fputs(kUsage, stdout);
    return 0;
  }

  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  std::string db_path, model = "thesis";
  if (args.db) {
    db_path = *args.db;
  } else if (!pnh.getParam("db", db_path)) {
    const char* env = std::getenv("PLACEKB_DB");
    db_path = env && *env ? env : "placekb.db";
  }
  if (args.model)
    model = *args.model;
  else
    pnh.getParam("model", model);

  std::unique_ptr<ros_node::Answerer> answers;
  try {
    ros_node::check_model_option(model);
    // Read-only (SQLite mode=ro), so a store relearned meanwhile is seen at the next call.
    answers = ros_node::Answerer::open(
        db_path,
        [](ros_node::LogLevel level, const std::string& msg) {
          if (level == ros_node::LogLevel::Warn)
            ROS_WARN("%s", msg.c_str());
          else
            ROS_INFO("%s", msg.c_str());
        },
        model);
  } catch (const std::exception& e) {
    ROS_FATAL("placekb-ros: %s", e.what());
    return 1;
  }

  auto get_costmap = [&](costmap_learning::GetCostmap::Request& req,
                         costmap_learning::GetCostmap::Response& res) {
    return serve("GetCostmap", [&] {
      ros_node::CostmapRequest q;
      q.object_type = req.object_type;
      q.placed_x = req.placed_x_object_positions;
      q.placed_y = req.placed_y_object_positions;
      q.placed_types = req.placed_object_types;
      q.context = req.context;
      q.name = req.name;
      q.kitchen = req.kitchen;
      q.table_id = req.table_id;
      q.location = req.location;
      auto a = answers->costmap(q);
      res.means = std::move(a.means);
      res.covs = std::move(a.covs);
      res.weights = std::move(a.weights);
      res.bottem_lefts.resize(a.bottom_lefts.size());
      for (size_t i = 0; i < a.bottom_lefts.size(); ++i) {
        res.bottem_lefts[i].x = a.bottom_lefts[i][0];
        res.bottem_lefts[i].y = a.bottom_lefts[i][1];
        res.bottem_lefts[i].z = a.bottom_lefts[i][2];
      }
      res.widths = std::move(a.widths);
      res.heights = std::move(a.heights);
      res.angles = std::move(a.angles);
    });
  };
  auto get_symbolic_location = [&](costmap_learning::GetSymbolicLocation::Request& req,
                                   costmap_learning::GetSymbolicLocation::Response& res) {
    return serve("GetSymbolicLocation", [&] {
      ros_node::SymbolicLocationRequest q;
      q.object_type = req.object_type;
      q.context = req.context;
      q.name = req.name;
      q.kitchen = req.kitchen;
      q.table_id = req.table_id;
      q.storage = req.storage;
      res.location = answers->symbolic_location(q);
    });
  };

  using CostmapFn =
      bool(costmap_learning::GetCostmap::Request&, costmap_learning::GetCostmap::Response&);
  using LocationFn = bool(costmap_learning::GetSymbolicLocation::Request&,
                          costmap_learning::GetSymbolicLocation::Response&);
  ros::ServiceServer s1 =
      nh.advertiseService("get_costmap", boost::function<CostmapFn>(get_costmap));
  ros::ServiceServer s2 = nh.advertiseService("get_symbolic_location",
                                              boost::function<LocationFn>(get_symbolic_location));
  ROS_INFO("placekb-ros: serving %s and %s from %s (model %s)", s1.getService().c_str(),
           s2.getService().c_str(), db_path.c_str(), model.c_str());
  ros::spin();
  return 0;
}
