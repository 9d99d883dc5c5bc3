// placekb generate: determinism, family counts, SPEC §1.1/§1.3 conformance of the files,
// and the habits the ground truth promises (docs/generator.md).
//
// Expected values come from outside the generator: the table extent and family counts
// from issue 6 / the thesis's Table 1, storage locations from thesis_placements.csv
// (read at run time), geometry recomputed here from the seat's facing angle.
// Some 700 lines because each habit of docs/generator.md is one case over one shared
// generated data set (generating is the slow part); a split would generate it twice.
#include <simdjson.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "base/error.h"
#include "generator/generator.h"
#include "ingest/ingest.h"
#include "learner/learn.h"
#include "learner/model.h"
#include "reasoner/placements.h"
#include "tests/test_support.h"

namespace gen = placekb::generator;
namespace fs = std::filesystem;

namespace {

// The island table of the thesis kitchen (issue 6).
constexpr double kX0 = -1.32, kX1 = -0.515, kY0 = 0.565, kY1 = 3.02;
constexpr double kPi = std::numbers::pi;

double wrap(double a) {
  a = std::remainder(a, 2 * kPi);
  if (a <= -kPi) a += 2 * kPi;
  return a;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::map<std::string, std::string> read_dir(const fs::path& dir) {
  std::map<std::string, std::string> m;
  // The marker `placekb generate` leaves (base/output_file.h) is no generated log.
  for (const auto& e : fs::directory_iterator(dir))
    if (!e.path().filename().string().starts_with(".placekb-"))
      m[e.path().filename().string()] = slurp(e);
  return m;
}

struct Ev {
  std::string id, type;
  double start, end;
  std::string acted, by, a, b, supported, supporting;
};

struct ParsedEvents {
  std::string episode;
  double start = 0, end = 0;
  std::map<std::string, std::string> kind, cls;  // by entity id
  std::vector<Ev> events;
};

std::string str(simdjson::dom::element e) {
  return std::string(std::string_view(e));
}

ParsedEvents parse_events(const fs::path& p) {
  simdjson::dom::parser parser;
  simdjson::dom::element doc = parser.load(p.string());
  ParsedEvents r;
  REQUIRE(str(doc["format"]) == "robcog-events/1");
  r.episode = str(doc["episode"]);
  CHECK(str(doc["kitchen"]) == "KITCHEN");
  CHECK(str(doc["human"]) == "THOMAS");
  CHECK(str(doc["context"]) == "TABLE-SETTING");
  CHECK(str(doc["table"]) == "rectangular_table");
  r.start = double(doc["start"]);
  r.end = double(doc["end"]);
  for (simdjson::dom::element e : doc["entities"].get_array()) {
    std::string id = str(e["id"]);
    std::string kind = str(e["kind"]);
    INFO(p.string() << " entity " << id);
    CHECK(r.kind.count(id) == 0);  // ids unique
    CHECK(std::set<std::string>{"object", "surface", "hand", "camera", "other"}.count(kind) == 1);
    r.kind[id] = kind;
    r.cls[id] = str(e["class"]);
    if (id == "IslandArea") {
      CHECK(double(e["pose"]["loc"]["x"]) == Approx((kX0 + kX1) / 2).margin(1e-3));
      CHECK(double(e["pose"]["loc"]["y"]) == Approx((kY0 + kY1) / 2).margin(1e-3));
      CHECK(double(e["size"]["x"]) == Approx(kX1 - kX0).margin(1e-3));
      CHECK(double(e["size"]["y"]) == Approx(kY1 - kY0).margin(1e-3));
    }
  }
  auto opt = [](simdjson::dom::element e, const char* k) {
    simdjson::dom::element v;
    return e[k].get(v) == simdjson::SUCCESS ? str(v) : std::string();
  };
  for (simdjson::dom::element e : doc["events"].get_array()) {
    Ev ev;
    ev.id = str(e["id"]);
    ev.type = str(e["type"]);
    ev.start = double(e["start"]);
    ev.end = double(e["end"]);
    ev.acted = opt(e, "objectActedOn");
    ev.by = opt(e, "performedBy");
    ev.supported = opt(e, "isSupported");
    ev.supporting = opt(e, "isSupporting");
    simdjson::dom::array contact;
    if (e["inContact"].get(contact) == simdjson::SUCCESS) {
      std::vector<std::string> c;
      for (auto x : contact) c.push_back(str(x));
      REQUIRE(c.size() == 2);
      ev.a = c[0];
      ev.b = c[1];
    }
    r.events.push_back(ev);
  }
  return r;
}

// PLACEKB_GEN_SEED lets a developer sweep seeds; the suite uses the defaults.
uint64_t seed_or(uint64_t dflt) {
  const char* s = std::getenv("PLACEKB_GEN_SEED");
  return s ? std::stoull(s) : dflt;
}

gen::GenOptions defaults() {
  gen::GenOptions o;
  o.seed = seed_or(o.seed);
  return o;
}

const gen::PlacementTruth* find(const gen::EpisodeTruth& ep, const std::string& type, int seat) {
  for (const auto& p : ep.placements)
    if (p.type == type && p.seat == seat) return &p;
  return nullptr;
}

}  // namespace

TEST_CASE("generate is deterministic per seed", "[generator]") {
  placekb::test::TempDir a("gen_a"), b("gen_b"), c("gen_c");
  gen::GenOptions o;
  o.episodes = 8;
  o.seed = 7;
  o.out_dir = a.path().string();
  auto ga = gen::generate(o);
  o.out_dir = b.path().string();
  auto gb = gen::generate(o);
  o.seed = 8;
  o.out_dir = c.path().string();
  gen::generate(o);

  auto fa = read_dir(a.path()), fb = read_dir(b.path()), fc = read_dir(c.path());
  REQUIRE(fa.size() == 16);  // EventData + RawData per episode
  CHECK(ga.files == 16);
  CHECK(fa == fb);
  REQUIRE(fc.size() == 16);
  int differing = 0;
  for (const auto& [name, content] : fa) differing += fc.at(name) != content;
  CHECK(differing == 16);

  // The in-memory truth equals the written one.
  o.seed = 7;
  auto gt = gen::ground_truth(o);
  CHECK(gt.files == 0);
  CHECK(gt.samples == ga.samples);
  REQUIRE(gt.episodes.size() == ga.episodes.size());
  for (size_t i = 0; i < gt.episodes.size(); ++i) {
    CHECK(gt.episodes[i].name == ga.episodes[i].name);
    REQUIRE(gt.episodes[i].placements.size() == ga.episodes[i].placements.size());
    for (size_t k = 0; k < gt.episodes[i].placements.size(); ++k) {
      CHECK(gt.episodes[i].placements[k].to_x == ga.episodes[i].placements[k].to_x);
      CHECK(gt.episodes[i].placements[k].object == ga.episodes[i].placements[k].object);
    }
  }
}

TEST_CASE("episode_names are the names generate gives, without simulating", "[generator]") {
  for (int n : {1, 4, 7, 36}) {
    gen::GenOptions o = defaults();
    o.episodes = n;
    std::vector<std::string> simulated;
    for (const auto& e : gen::ground_truth(o).episodes) simulated.push_back(e.name);
    CHECK(gen::episode_names(n) == simulated);
    CHECK(simulated.size() == static_cast<size_t>(n));
  }
}

TEST_CASE("episode families follow the thesis's Table 1", "[generator]") {
  auto gt = gen::ground_truth(defaults());
  std::map<std::string, int> n;
  for (const auto& ep : gt.episodes) {
    auto cut = ep.name.rfind('_');
    n[ep.name.substr(0, cut)]++;
    CHECK(ep.name.substr(0, cut) == gen::family_name(ep.family));
  }
  CHECK(n == std::map<std::string, int>{{"human-muesli", 5},
                                        {"rob-muesli", 11},
                                        {"right_side_table_muesli", 9},
                                        {"full_breakfast_setup", 11}});
  for (int total : {1, 7, 100, 10000}) {
    auto c = gen::family_counts(total);
    CHECK(c[0] + c[1] + c[2] + c[3] == total);
    const double w[4] = {5, 11, 9, 11};
    for (int i = 0; i < 4; ++i) CHECK(std::abs(c[i] - total * w[i] / 36) < 1.0);
  }
  CHECK_THROWS_AS(gen::family_counts(0), placekb::Error);

  // Muesli families set one seat with a cereal setup; right_side_table_muesli only the
  // right bottom corner (the seat at the table's x_max edge with the smaller y);
  // full_breakfast_setup several seats with plates, knives and forks.
  for (const auto& ep : gt.episodes) {
    INFO(ep.name);
    std::set<std::string> types;
    for (const auto& p : ep.placements) types.insert(p.type);
    CHECK(types.count("BowlLarge"));
    CHECK(types.count("SpoonSoup"));
    if (ep.family == gen::Family::FullBreakfastSetup) {
      CHECK(ep.seats.size() >= 2);
      CHECK(types.count("PlateClassic28"));
      CHECK(types.count("KnifeTable"));
      CHECK(types.count("ForkTable"));
    } else {
      REQUIRE(ep.seats.size() == 1);
      CHECK((types.count("JaNougatBits") || types.count("KoellnMuesliKnusperHonigNuss")));
      CHECK(types.count("BaerenMarkeFrischeAlpenmilch38"));
      CHECK(!types.count("PlateClassic28"));
    }
    if (ep.family == gen::Family::RightSideTableMuesli) {
      const auto& s = gen::seats()[static_cast<size_t>(ep.seats[0])];
      CHECK(kX1 - s.x < 0.25);                // near the right (x_max) edge
      CHECK(s.y - kY0 < 0.25 * (kY1 - kY0));  // in the bottom quarter
    }
  }
}

TEST_CASE("seats face into the table from its nearest edge", "[generator]") {
  REQUIRE(gen::seats().size() == 4);
  for (const auto& s : gen::seats()) {
    INFO(s.name);
    CHECK(s.x > kX0);
    CHECK(s.x < kX1);
    CHECK(s.y > kY0);
    CHECK(s.y < kY1);
    const double d[4] = {s.x - kX0, kX1 - s.x, s.y - kY0, kY1 - s.y};
    int e = static_cast<int>(std::min_element(d, d + 4) - d);
    const double ex[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};  // away from that edge
    CHECK(std::cos(s.facing) == Approx(ex[e][0]).margin(1e-9));
    CHECK(std::sin(s.facing) == Approx(ex[e][1]).margin(1e-9));
    // The person (30 cm behind the setting) stands off the table.
    double px = s.x - 0.3 * std::cos(s.facing), py = s.y - 0.3 * std::sin(s.facing);
    CHECK(!(px > kX0 && px < kX1 && py > kY0 && py < kY1));
  }
}

TEST_CASE("ground truth: destinations on the table, habits per seat", "[generator]") {
  auto gt = gen::ground_truth(defaults());
  std::map<int, std::vector<std::pair<double, double>>> bowls;
  int spoons = 0, cutlery = 0, cups = 0;
  std::set<std::string> arms;
  for (const auto& ep : gt.episodes) {
    INFO(ep.name);
    for (const auto& p : ep.placements) {
      INFO(p.object);
      CHECK(p.to_x > kX0);
      CHECK(p.to_x < kX1);
      CHECK(p.to_y > kY0);
      CHECK(p.to_y < kY1);
      CHECK(p.destination == "IslandArea");
      CHECK(p.grasp_start < p.rest);
      arms.insert(p.arm);
      CHECK(p.hand == (p.arm == "LEFT" ? ep.left_hand : ep.right_hand));
      if (p.type == "BowlLarge") bowls[p.seat].emplace_back(p.to_x, p.to_y);
    }
    for (int seat : ep.seats) {
      const auto& s = gen::seats()[static_cast<size_t>(seat)];
      const double fx = std::cos(s.facing), fy = std::sin(s.facing);
      const double rx = fy, ry = -fx;  // the person's right
      const auto* bowl = find(ep, "BowlLarge", seat);
      REQUIRE(bowl);
      if (const auto* spoon = find(ep, "SpoonSoup", seat)) {
        double dx = spoon->to_x - bowl->to_x, dy = spoon->to_y - bowl->to_y;
        CHECK(dx * rx + dy * ry > 0.06);  // to the right ...
        CHECK(dx * rx + dy * ry < 0.20);  // ... by about 12 cm
        CHECK(std::abs(dx * fx + dy * fy) < 0.08);
        ++spoons;
      }
      for (const char* t : {"SpoonSoup", "KnifeTable", "ForkTable"}) {
        if (const auto* c = find(ep, t, seat)) {
          // Perpendicular to the near edge, the tip away from it (handle, the mesh's +x,
          // towards the person as in the thesis data).
          CHECK(std::abs(wrap(c->to_yaw - (s.facing + kPi))) < 0.35);
          ++cutlery;
        }
      }
      if (const auto* cup = find(ep, "Cup", seat)) {
        double dx = cup->to_x - bowl->to_x, dy = cup->to_y - bowl->to_y;
        CHECK(dx * fx + dy * fy > 0.07);  // beyond the bowl ...
        CHECK(dx * fx + dy * fy < 0.25);
        CHECK(std::abs(dx * rx + dy * ry) > 0.06);  // ... to the left or right
        CHECK(std::abs(dx * rx + dy * ry) < 0.22);
        ++cups;
      }
    }
  }
  CHECK(spoons >= 36);
  CHECK(cutlery > spoons);
  CHECK(cups > 10);
  CHECK(arms == std::set<std::string>{"LEFT", "RIGHT"});
  // Bowls scatter a few cm around their seat centre.
  REQUIRE(bowls.size() == 4);
  for (const auto& [seat, pts] : bowls) {
    const auto& s = gen::seats()[static_cast<size_t>(seat)];
    INFO(s.name << " n=" << pts.size());
    CHECK(pts.size() >= 5);
    double mx = 0, my = 0;
    for (auto [x, y] : pts) mx += x, my += y;
    mx /= pts.size(), my /= pts.size();
    CHECK(std::hypot(mx - s.x, my - s.y) < 0.03);
    double v = 0;
    for (auto [x, y] : pts) v += (x - mx) * (x - mx) + (y - my) * (y - my);
    double sd = std::sqrt(v / (2.0 * (pts.size() - 1)));  // per axis
    CHECK(sd > 0.01);
    CHECK(sd < 0.045);
  }
}

TEST_CASE("seats-random destinations have no structure", "[generator]") {
  gen::GenOptions o = defaults();
  o.seats_random = true;
  auto gt = gen::ground_truth(o);
  std::vector<double> ys;
  int right_of_bowl = 0, pairs = 0;
  for (const auto& ep : gt.episodes) {
    CHECK(ep.seats.empty());
    const gen::PlacementTruth* bowl = nullptr;
    for (const auto& p : ep.placements) {
      CHECK(p.to_x > kX0);
      CHECK(p.to_x < kX1);
      CHECK(p.to_y > kY0);
      CHECK(p.to_y < kY1);
      CHECK(p.seat == -1);
      if (p.type == "BowlLarge") ys.push_back(p.to_y), bowl = bowl ? bowl : &p;
      if (p.type == "SpoonSoup" && bowl) {
        ++pairs;
        double d = std::hypot(p.to_x - bowl->to_x, p.to_y - bowl->to_y);
        right_of_bowl += d < 0.2;
      }
    }
  }
  double m = 0, v = 0;
  for (double y : ys) m += y;
  m /= ys.size();
  for (double y : ys) v += (y - m) * (y - m);
  CHECK(std::sqrt(v / ys.size()) > 0.4);  // uniform over 2.35 m: about 0.68
  CHECK(pairs > 30);
  CHECK(right_of_bowl < pairs / 4);
}

TEST_CASE("storage locations are the thesis's", "[generator]") {
  auto csv = placekb::test::shared_file("thesis_placements.csv");
  if (!csv) return;
  // type -> (from-location, min/max from-x, from-y) as seen in the thesis data
  struct Range {
    std::set<std::string> locs;
    double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  };
  std::map<std::string, Range> seen;
  std::ifstream in(*csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    REQUIRE(f.size() == 14);
    auto& r = seen[f[3]];
    r.locs.insert(f[4]);
    if (f[5] == "NIL" || f[5].empty()) continue;
    double x = std::stod(f[5]), y = std::stod(f[6]);
    r.x0 = std::min(r.x0, x), r.x1 = std::max(r.x1, x);
    r.y0 = std::min(r.y0, y), r.y1 = std::max(r.y1, y);
  }
  auto gt = gen::ground_truth(defaults());
  std::set<std::string> covered;
  for (const auto& ep : gt.episodes)
    for (const auto& p : ep.placements) {
      auto it = seen.find(p.type);
      if (it == seen.end()) continue;  // ForkTable, Koelln: not in the thesis export
      INFO(p.type << " from " << p.storage << " at " << p.from_x << "," << p.from_y);
      covered.insert(p.type);
      CHECK(it->second.locs.count(p.storage) == 1);
      CHECK(p.from_x >= it->second.x0 - 0.01);
      CHECK(p.from_x <= it->second.x1 + 0.01);
      CHECK(p.from_y >= it->second.y0 - 0.01);
      CHECK(p.from_y <= it->second.y1 + 0.01);
    }
  CHECK(covered.size() == seen.size());  // every thesis type is generated
}

TEST_CASE("generated files follow SPEC 1.1 and 1.3", "[generator]") {
  placekb::test::TempDir dir("gen_spec");
  gen::GenOptions o;
  o.out_dir = dir.path().string();
  o.seed = seed_or(3);
  auto gt = gen::generate(o);
  REQUIRE(gt.episodes.size() == 36);
  uint64_t total_samples = 0;
  for (const auto& ep : gt.episodes) {
    INFO(ep.name);
    auto evp = dir.path() / ("EventData_" + ep.name + ".json");
    auto rawp = dir.path() / ("RawData_" + ep.name + ".json");
    REQUIRE(fs::exists(evp));
    REQUIRE(fs::exists(rawp));
    ParsedEvents pe = parse_events(evp);
    CHECK(pe.episode == ep.name);
    const std::set<std::string> kOpen = {"OpeningDrawer", "OpeningDoor"};
    const std::set<std::string> kClose = {"ClosingDrawer", "ClosingDoor"};

    std::set<std::string> event_ids;
    std::map<std::string, int> grasps_per_object;
    for (const auto& e : pe.events) {
      INFO(e.id);
      CHECK(event_ids.insert(e.id).second);
      CHECK(pe.kind.count(e.id) == 0);
      CHECK(e.start <= e.end);
      CHECK(e.start >= pe.start);
      CHECK(e.end <= pe.end);
      for (const auto* ref : {&e.acted, &e.by, &e.a, &e.b, &e.supported, &e.supporting})
        if (!ref->empty()) CHECK(pe.kind.count(*ref) == 1);  // declared
      if (!e.by.empty()) CHECK(pe.kind[e.by] == "hand");
      if (e.type == "GraspingSomething") {
        CHECK(pe.kind[e.acted] == "object");
        grasps_per_object[e.acted]++;
      }
      if (e.type == "SupportedBySituation") {
        CHECK(pe.kind[e.supported] == "object");
        CHECK(pe.kind[e.supporting] == "surface");
      }
    }
    int objects = 0;
    for (const auto& [id, k] : pe.kind)
      if (k == "object") {
        ++objects;
        CHECK(grasps_per_object[id] == 1);
      }
    CHECK(objects == static_cast<int>(ep.placements.size()));

    for (const auto& g : pe.events) {
      if (g.type != "GraspingSomething") continue;
      INFO(g.id << " on " << g.acted);
      int placing = 0, storage = 0, table = 0, opened = 0, closed = 0;
      // Actions are sequential: the previous grasp ends before this one's drawer opens.
      double prev_end = pe.start;
      for (const auto& e : pe.events)
        if (e.type == "GraspingSomething" && e.end < g.start) prev_end = std::max(prev_end, e.end);
      std::string store;
      for (const auto& e : pe.events)
        if (e.type == "SupportedBySituation" && e.supported == g.acted &&
            e.supporting != "IslandArea")
          store = e.supporting;
      for (const auto& e : pe.events) {
        if (e.type == "PlacingSomething" && e.acted == g.acted) {
          ++placing;
          CHECK(e.by == g.by);
          CHECK(g.start < e.start);
          CHECK(e.end == g.end);
          CHECK(g.end - e.start > 0.25);
          CHECK(g.end - e.start < 0.65);
        }
        if (e.type == "SupportedBySituation" && e.supported == g.acted) {
          if (e.supporting == "IslandArea") {
            ++table;
            CHECK(e.start >= g.end);  // meets the rest, within 1 s
            CHECK(e.start <= g.end + 1.0);
            CHECK(e.end == pe.end);
          } else {
            ++storage;
            CHECK(e.start == pe.start);
            CHECK(e.end == g.start);  // meets the grasp
          }
        }
        // The drawer/door is opened just before the grasp and closed just after it.
        const bool ours = e.acted == store || pe.cls[e.acted] == "FridgeDoor";
        if (kOpen.count(e.type) && e.start >= prev_end && e.end <= g.start) {
          CHECK(ours);
          ++opened;
        }
        if (kClose.count(e.type) && e.start >= g.start && e.end < g.end) {
          CHECK(ours);
          ++closed;
        }
      }
      CHECK(placing == 1);
      CHECK(storage == 1);
      CHECK(table == 1);
      CHECK(opened == 1);
      CHECK(closed == 1);
    }

    // Ground truth agrees with the file.
    for (const auto& p : ep.placements) {
      CHECK(pe.cls.at(p.object) == p.type);
      CHECK(pe.cls.at(p.hand) == (p.arm == "LEFT" ? "LeftHand" : "RightHand"));
      CHECK(pe.kind.at(p.storage) == "surface");
    }

    // RawData: one document per line; a frame grid at 30–90 Hz; the first line logs
    // every entity; later lines only entities whose pose changed.
    CHECK(ep.rate_hz >= 30);
    CHECK(ep.rate_hz <= 90);
    const double dt = 1.0 / ep.rate_hz;
    std::ifstream in(rawp);
    std::string line;
    simdjson::dom::parser parser;
    double last_t = -1;
    size_t lines = 0, consecutive = 0;
    std::map<std::string, std::vector<double>> last_pose;
    std::map<std::string, std::pair<double, std::vector<double>>> first_move, final_pose;
    std::map<std::string, std::vector<std::vector<double>>> track;
    uint64_t samples = 0;
    while (std::getline(in, line)) {
      simdjson::dom::element doc = parser.parse(line);
      double t = double(doc["timestamp"]);
      CHECK(t >= last_t);
      double k = (t - pe.start) / dt;
      CHECK(std::abs(k - std::round(k)) * dt < 2e-6);  // on the frame grid
      if (lines > 0 && std::abs(t - last_t - dt) < 2e-6) ++consecutive;
      std::set<std::string> ids;
      for (simdjson::dom::element e : doc["entities"].get_array()) {
        std::string id = str(e["id"]);
        REQUIRE(pe.kind.count(id) == 1);  // declared in the event log
        CHECK(str(e["class"]) == pe.cls[id]);
        std::vector<double> pose = {double(e["loc"]["x"]), double(e["loc"]["y"]),
                                    double(e["loc"]["z"]), double(e["rot"]["x"]),
                                    double(e["rot"]["y"]), double(e["rot"]["z"]),
                                    double(e["rot"]["w"])};
        double qn = pose[3] * pose[3] + pose[4] * pose[4] + pose[5] * pose[5] + pose[6] * pose[6];
        CHECK(qn == Approx(1.0).margin(1e-5));
        if (lines > 0) {
          CHECK(last_pose.at(id) != pose);  // logged only when moved
          if (!first_move.count(id)) first_move[id] = {t, pose};
        }
        final_pose[id] = {t, pose};
        last_pose[id] = pose;
        if (pe.kind[id] == "object") track[id].push_back(pose);
        ids.insert(id);
        ++samples;
      }
      if (lines == 0) {
        CHECK(t == pe.start);
        CHECK(ids.size() == pe.kind.size());
      }
      last_t = t;
      ++lines;
    }
    CHECK(last_t <= pe.end);
    CHECK(consecutive > lines / 2);  // the stream is mostly continuous frames
    CHECK(samples == ep.samples);
    total_samples += samples;

    // Objects rest in storage until grasped and at their destination from the rest on.
    for (const auto& p : ep.placements) {
      INFO(p.object);
      REQUIRE(first_move.count(p.object));
      CHECK(first_move[p.object].first > p.grasp_start);
      CHECK(final_pose[p.object].first <= p.rest);
      const auto& f = final_pose[p.object].second;
      CHECK(f[0] == Approx(p.to_x).margin(1e-4));
      CHECK(f[1] == Approx(p.to_y).margin(1e-4));
      CHECK(std::abs(wrap(2 * std::atan2(f[5], f[6]) - p.to_yaw)) < 1e-4);
      CHECK(f[2] == Approx(p.to_z).margin(1e-4));
      const auto& s0 = track[p.object].front();
      CHECK(s0[0] == Approx(p.from_x).margin(1e-4));
      CHECK(s0[1] == Approx(p.from_y).margin(1e-4));
      // Hand jitter and a lift arc: the carry leaves the straight line from -> to.
      double lx = p.to_x - p.from_x, ly = p.to_y - p.from_y, len = std::hypot(lx, ly);
      double off = 0, top = -1;
      for (const auto& q : track[p.object]) {
        off = std::max(off, std::abs((q[0] - p.from_x) * ly - (q[1] - p.from_y) * lx) / len);
        top = std::max(top, q[2]);
      }
      CHECK(off > 0.002);
      CHECK(off < 0.05);
      CHECK(top > std::max(p.from_z, p.to_z) + 0.05);
    }
  }
  CHECK(total_samples == gt.samples);
}

TEST_CASE("ingested generated episodes yield the generator's placements", "[generator][ingest]") {
  placekb::test::TempDir dir("gen_ingest");
  gen::GenOptions o = defaults();
  o.out_dir = (dir.path() / "episodes").string();
  auto gt = gen::generate(o);
  auto store = placekb::db::Store::open(dir.file("kb.db"));
  placekb::ingest::Options io;
  auto report = placekb::ingest::ingest_paths(store, {o.out_dir}, io);
  CHECK(report.skipped.empty());
  REQUIRE(report.episodes.size() == gt.episodes.size());
  placekb::reasoner::refresh_placements(store);
  auto rows = placekb::db::list_placements(store);

  std::map<std::pair<std::string, std::string>, const placekb::db::Placement*> by_object;
  for (const auto& r : rows) by_object[{r.episode, r.object}] = &r;
  size_t n = 0;
  for (const auto& ep : gt.episodes) {
    for (const auto& p : ep.placements) {
      INFO(ep.name << " " << p.object);
      auto it = by_object.find({ep.name, p.object});
      REQUIRE(it != by_object.end());
      const auto& r = *it->second;
      ++n;
      CHECK(r.complete);
      CHECK(r.type == p.type);
      CHECK(r.kitchen == "KITCHEN");
      CHECK(r.human == "THOMAS");
      CHECK(r.context == "TABLE-SETTING");
      CHECK(r.table == "rectangular_table");
      CHECK(r.from_location.value_or("") == p.storage);  // the drawer the generator used
      CHECK(r.to_location.value_or("") == "IslandArea");
      CHECK(r.arm == p.arm);  // the hand the generator used
      REQUIRE(r.from);
      REQUIRE(r.to);
      CHECK(r.from->x == Approx(p.from_x).margin(1e-4));
      CHECK(r.from->y == Approx(p.from_y).margin(1e-4));
      CHECK(r.to->x == Approx(p.to_x).margin(1e-4));
      CHECK(r.to->y == Approx(p.to_y).margin(1e-4));
      CHECK(std::abs(wrap(r.to->yaw - p.to_yaw)) < 1e-3);
      CHECK(std::abs(wrap(r.from->yaw - p.from_yaw)) < 1e-3);
      // The table's pose is in the event log: destinations also in its frame.
      REQUIRE(r.to_surface);
      CHECK(r.to_surface->x == Approx(p.to_x - (kX0 + kX1) / 2).margin(1e-3));
      CHECK(r.to_surface->y == Approx(p.to_y - (kY0 + kY1) / 2).margin(1e-3));
    }
  }
  CHECK(rows.size() == n);

  // The ground truth is recovered: learned BowlLarge destinations sit at the seats, and
  // the spoon related to each bowl component lies to the right of it.
  placekb::learner::learn(store);
  const placekb::learner::Key key{"KITCHEN", "THOMAS", "TABLE-SETTING", "rectangular_table"};
  auto bowl =
      placekb::learner::load_model(store, key, "BowlLarge", placekb::learner::Role::Destination);
  REQUIRE(bowl);
  CHECK(bowl->components.size() == 4);
  auto near_seat = [](const Eigen::Vector2d& m) {
    double best = 1e9;
    for (const auto& s : gen::seats()) best = std::min(best, std::hypot(m.x() - s.x, m.y() - s.y));
    return best;
  };
  for (const auto& c : bowl->components) CHECK(near_seat(c.mean) < 0.05);
  for (const auto& s : gen::seats()) {
    INFO(s.name);
    double best = 1e9;
    for (const auto& c : bowl->components)
      best = std::min(best, std::hypot(c.mean.x() - s.x, c.mean.y() - s.y));
    CHECK(best < 0.05);
  }
  auto spoon =
      placekb::learner::load_model(store, key, "SpoonSoup", placekb::learner::Role::Destination);
  REQUIRE(spoon);
  auto rel = placekb::learner::load_relations(store, key, "BowlLarge", "SpoonSoup");
  REQUIRE(rel.size() == bowl->components.size());
  for (const auto& r : rel) {
    const auto& b = bowl->components.at(static_cast<size_t>(r.comp_a)).mean;
    const auto& sp = spoon->components.at(static_cast<size_t>(r.comp_b)).mean;
    const gen::Seat* seat = nullptr;
    for (const auto& s : gen::seats())
      if (std::hypot(b.x() - s.x, b.y() - s.y) < 0.05) seat = &s;
    REQUIRE(seat);
    INFO(seat->name);
    double right =
        (sp.x() - b.x()) * std::sin(seat->facing) - (sp.y() - b.y()) * std::cos(seat->facing);
    CHECK(right > 0.05);
    CHECK(right < 0.15);
  }
}

TEST_CASE("placekb generate: summary on stdout, usage errors exit 2", "[generator][cli]") {
  std::string exe = std::string(PLACEKB_BUILD_DIR) + "/placekb";
  if (!fs::exists(exe)) {
    WARN("SKIPPED: " << exe << " is not built");
    return;
  }
  placekb::test::TempDir dir("gen_cli");
  auto run = [&](const std::string& args) {
    std::string cmd = fmt::format("'{}' generate {} >'{}' 2>'{}'", exe, args, dir.file("out.txt"),
                                  dir.file("err.txt"));
    int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  REQUIRE(run(fmt::format("--out '{}' --episodes 3 --seed 5", dir.file("eps"))) == 0);
  std::string out = slurp(dir.file("out.txt"));
  // Three episodes: largest remainders of 3 * 5:11:9:11 / 36 go to rob-muesli,
  // full_breakfast_setup and right_side_table_muesli.
  CHECK(out.rfind("generated 3 episodes: 6 files, ", 0) == 0);
  CHECK(std::count(out.begin(), out.end(), '\n') == 1);
  for (const char* f : {"EventData_rob-muesli_1.json", "RawData_full_breakfast_setup_1.json",
                        "EventData_right_side_table_muesli_1.json"})
    CHECK(fs::exists(dir.path() / "eps" / f));
  // The same episode as the API writes for these options.
  placekb::test::TempDir api("gen_cli_api");
  gen::GenOptions o;
  o.out_dir = api.path().string();
  o.episodes = 3;
  o.seed = 5;
  auto gt = gen::generate(o);
  CHECK(read_dir(api.path()) == read_dir(dir.path() / "eps"));
  CHECK(out.find(fmt::format(" {} pose samples", gt.samples)) != std::string::npos);

  CHECK(run("--episodes 3") == 2);  // --out is required
  CHECK(run(fmt::format("--out '{}' --episodes 0", dir.file("zero"))) == 2);
  CHECK(!fs::exists(dir.file("zero")));
}

TEST_CASE("the progress hook sees every episode", "[generator]") {
  gen::GenOptions o;
  o.episodes = 5;
  std::vector<std::pair<int, int>> calls;
  o.progress = [&](int done, int total) { calls.emplace_back(done, total); };
  gen::ground_truth(o);
  CHECK(calls == std::vector<std::pair<int, int>>{{1, 5}, {2, 5}, {3, 5}, {4, 5}, {5, 5}});
}
