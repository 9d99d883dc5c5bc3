// Episode simulation and file writing for placekb::generator (see generator.h and
// docs/generator.md). One episode is planned (which objects go where), then acted out on
// a timeline (hand reaches, drawer opening, carry, release), which yields the events and
// a list of motion segments; the pose stream is those segments sampled at the frame rate.
// One long file on purpose: the three steps (planning, acting, writing; see
// the section rules) share this file's private Item, Episode and Segment types, and the
// sections are where it would split.
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <random>
#include <set>
#include <string_view>

#include "base/error.h"
#include "generator/generator.h"

namespace placekb::generator {
namespace {

constexpr double kPi = std::numbers::pi;

double wrap(double a) {  // into (-pi, pi]
  a = std::remainder(a, 2 * kPi);
  if (a <= -kPi) a += 2 * kPi;
  return a;
}

double round4(double v) {
  return std::round(v * 1e4) / 1e4;
}

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// Uniforms and normals computed here from mt19937_64's raw output, so that the
// stream is the same on every standard library.
class Rng {
 public:
  explicit Rng(uint64_t seed) : g_(seed) {}
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  int index(int n) { return std::min(n - 1, static_cast<int>(uniform() * n)); }
  bool bernoulli(double p) { return uniform() < p; }
  double normal(double mu, double sigma) {  // Box-Muller, both values used
    if (has_spare_) {
      has_spare_ = false;
      return mu + sigma * spare_;
    }
    double u1 = 1.0 - uniform();  // (0, 1]
    double u2 = uniform();
    double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2 * kPi * u2);
    has_spare_ = true;
    return mu + sigma * r * std::cos(2 * kPi * u2);
  }
  std::string suffix() {  // 4 characters, like the Unreal logger's ids
    static constexpr std::string_view abc =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
    std::string s(4, ' ');
    for (auto& c : s) c = abc[static_cast<size_t>(index(static_cast<int>(abc.size())))];
    return s;
  }

 private:
  std::mt19937_64 g_;
  bool has_spare_ = false;
  double spare_ = 0;
};

// ---- the kitchen's object types ------------------------------------------------------

enum class Opener { Drawer, FridgeDoor };

struct StorageSpec {
  size_t surface;  // index into storage_surfaces()
  Opener opener;
  double pull;  // direction (sign of x) in which the drawer/door opens
};

const std::vector<StorageSpec>& storage_specs() {
  static const std::vector<StorageSpec> s = {
      {0, Opener::Drawer, -1},     {1, Opener::Drawer, -1}, {2, Opener::Drawer, +1},
      {3, Opener::Drawer, +1},     {4, Opener::Drawer, -1}, {5, Opener::FridgeDoor, -1},
      {6, Opener::FridgeDoor, -1},
  };
  return s;
}

// Per type: where in its storage it lies (the box spanned by the thesis CSV's from-x and
// from-y for that type, and the circular mean and spread of its from-orient).
struct TypeInfo {
  std::string_view type;
  size_t storage;  // index into storage_specs()
  double x0, x1, y0, y1;
  double yaw_mu, yaw_sd;
  double height;   // m; the pose is the object's centre
  double p_right;  // probability of the right hand (the CSV's arm ratio per type)
};

const TypeInfo& type_info(std::string_view type) {
  static const std::vector<TypeInfo> t = {
      {"BowlLarge", 2, -0.952, -0.569, 0.688, 1.902, -0.39, 0.49, 0.07, 0.78},
      {"PlateClassic28", 3, -1.212, -0.663, 0.920, 1.804, 0.09, 0.13, 0.02, 0.77},
      {"SpoonSoup", 0, 0.935, 1.436, 0.819, 0.981, kPi, 0.06, 0.012, 0.77},
      {"SpoonDessert", 0, 0.906, 1.169, 0.964, 1.000, kPi, 0.2, 0.01, 0.67},
      {"KnifeTable", 0, 0.950, 1.399, 1.136, 1.203, 3.07, 0.1, 0.01, 0.52},
      // Not in the thesis export: between the dessert spoons and the knives.
      {"ForkTable", 0, 0.950, 1.399, 1.030, 1.110, kPi, 0.1, 0.01, 0.50},
      {"Cup", 1, 0.915, 1.188, 1.040, 1.169, 0.03, 0.1, 0.09, 0.63},
      {"GlassRound", 1, 0.947, 1.193, 0.707, 0.711, -0.01, 0.08, 0.10, 0.63},
      {"JaNougatBits", 4, 1.257, 1.310, 1.402, 1.457, 1.75, 0.015, 0.30, 0.17},
      // Not in the thesis export: beside the JaNougatBits.
      {"KoellnMuesliKnusperHonigNuss", 4, 1.257, 1.310, 1.340, 1.390, 1.75, 0.03, 0.28, 0.20},
      {"BaerenMarkeFrischeAlpenmilch38", 5, 1.118, 1.231, -1.308, -1.090, 1.44, 0.18, 0.20, 0.68},
      {"HohesCOrange", 6, 1.644, 1.675, -0.961, -0.923, 0.01, 0.06, 0.25, 0.08},
  };
  for (const auto& i : t)
    if (i.type == type) return i;
  throw Error(Error::Kind::Internal, fmt::format("generator: unknown type {}", type));
}

// ---- planning: which objects go where --------------------------------------------------

enum class YawRule {
  Keep,          // roughly the storage yaw (round things, plates, glasses)
  Cutlery,       // perpendicular to the near edge: facing + pi, as in the thesis data
  ParallelEdge,  // dessert spoon above the plate
  CupHandle,     // handle to the person's right
  FaceSeat,      // boxes and bottles with their front to the person
};

struct Item {
  std::string type;
  int seat;     // -1: shared or random
  double x, y;  // destination, map frame
  double yaw;   // destination yaw, or NaN for "derive from storage yaw"
  double z_extra = 0;
};

struct Pose {
  double x, y, z, yaw;
};

// The episode's seats: the layout (opts.table_seats of layout_seats()), each moved by the
// seat-pose jitter when one is asked for (drawn only then, so the default files stay
// what they were).
thread_local std::vector<Seat> tl_episode_seats;

void place_at_seat(std::vector<Item>& items, Rng& rng, const std::string& type, int seat, double dx,
                   double dy, double right, double fwd, YawRule rule) {
  const Seat& s = tl_episode_seats[static_cast<size_t>(seat)];
  const double fx = std::cos(s.facing), fy = std::sin(s.facing);
  const double rx = std::sin(s.facing), ry = -std::cos(s.facing);
  Item it{type, seat, 0, 0, std::nan("")};
  it.x = s.x + dx + right * rx + fwd * fx + rng.normal(0, 0.012);
  it.y = s.y + dy + right * ry + fwd * fy + rng.normal(0, 0.012);
  switch (rule) {
    case YawRule::Keep:
      break;
    case YawRule::Cutlery:
      it.yaw = wrap(s.facing + kPi + rng.normal(0, 0.08));
      break;
    case YawRule::ParallelEdge:
      it.yaw = wrap(s.facing + kPi / 2 + rng.normal(0, 0.08));
      break;
    case YawRule::CupHandle:
      it.yaw = wrap(s.facing - kPi / 2 + rng.normal(0, 0.25));
      break;
    case YawRule::FaceSeat:
      it.yaw = wrap(s.facing + kPi + rng.normal(0, 0.15));
      break;
  }
  items.push_back(std::move(it));
}

std::vector<Item> plan(const GenOptions& opts, Family fam, Rng& rng, std::vector<int>& used_seats) {
  std::vector<Item> items;
  tl_episode_seats = layout_seats(opts.table_seats);
  if (opts.seat_jitter > 0 || opts.facing_jitter_deg > 0) {
    for (auto& st : tl_episode_seats) {
      if (opts.seat_jitter > 0) {
        st.x += rng.normal(0, opts.seat_jitter);
        st.y += rng.normal(0, opts.seat_jitter);
      }
      if (opts.facing_jitter_deg > 0)
        st.facing = wrap(st.facing + rng.normal(0, opts.facing_jitter_deg * kPi / 180));
    }
  }
  auto one_person = [&](int seat, const std::string& cereal, const std::string& drink) {
    seat = std::min(seat, static_cast<int>(tl_episode_seats.size()) - 1);  // small layouts
    used_seats = {seat};
    // The person sits a little differently every time: the whole setting shifts.
    double dx = rng.normal(0, 0.02), dy = rng.normal(0, 0.02);
    double side = rng.bernoulli(0.6) ? 1.0 : -1.0;  // cup top-right or top-left
    place_at_seat(items, rng, "BowlLarge", seat, dx, dy, 0, 0, YawRule::Keep);
    place_at_seat(items, rng, "SpoonSoup", seat, dx, dy, 0.13, 0, YawRule::Cutlery);
    place_at_seat(items, rng, cereal, seat, dx, dy, -0.10, 0.28, YawRule::FaceSeat);
    place_at_seat(items, rng, "BaerenMarkeFrischeAlpenmilch38", seat, dx, dy, 0.10, 0.30,
                  YawRule::FaceSeat);
    if (!drink.empty())
      place_at_seat(items, rng, drink, seat, dx, dy, side * 0.14, 0.15,
                    drink == "Cup" ? YawRule::CupHandle : YawRule::Keep);
    if (rng.bernoulli(0.3)) std::swap(items[2], items[3]);  // milk before cereal
  };
  auto drink = [&](double p_present) -> std::string {
    if (!rng.bernoulli(p_present)) return "";
    return rng.bernoulli(0.5) ? "Cup" : "GlassRound";
  };
  switch (fam) {
    case Family::HumanMuesli:
      one_person(2, "JaNougatBits", drink(0.85));
      break;
    case Family::RobMuesli:
      one_person(1, rng.bernoulli(0.5) ? "JaNougatBits" : "KoellnMuesliKnusperHonigNuss",
                 drink(0.85));
      break;
    case Family::RightSideTableMuesli:
      one_person(0, "JaNougatBits", drink(0.85));
      break;
    case Family::FullBreakfastSetup: {
      std::vector<int> all;
      for (int i = 0; i < static_cast<int>(tl_episode_seats.size()); ++i) all.push_back(i);
      for (size_t i = all.size() - 1; i > 0; --i)
        std::swap(all[i], all[static_cast<size_t>(rng.index(static_cast<int>(i) + 1))]);
      int count = 0;
      if (opts.max_seats_per_episode > 0) {  // --seats-per-episode MIN-MAX
        const int lo = std::max(1, opts.min_seats_per_episode);
        const int hi = std::max(lo, opts.max_seats_per_episode);
        count = lo + rng.index(hi - lo + 1);
      } else {
        count = 2 + rng.index(3);  // 2..4 seats
      }
      count = std::min<int>(count, static_cast<int>(all.size()));
      used_seats.assign(all.begin(), all.begin() + count);
      struct Setting {
        double dx, dy, side;
        bool dessert;
      };
      std::vector<Setting> st;
      for (size_t i = 0; i < used_seats.size(); ++i)
        st.push_back({rng.normal(0, 0.02), rng.normal(0, 0.02), rng.bernoulli(0.6) ? 1.0 : -1.0,
                      rng.bernoulli(0.5)});
      // Like a person laying a table: all plates first, then bowls, cutlery, drinks.
      struct Part {
        const char* type;
        double right, fwd;
        YawRule rule;
      };
      const Part parts[] = {{"PlateClassic28", 0, 0, YawRule::Keep},
                            {"BowlLarge", 0, 0, YawRule::Keep},
                            {"SpoonSoup", 0.13, 0, YawRule::Cutlery},
                            {"KnifeTable", 0.18, 0, YawRule::Cutlery},
                            {"ForkTable", -0.17, 0, YawRule::Cutlery},
                            {"SpoonDessert", 0, 0.17, YawRule::ParallelEdge},
                            {"Cup", 0.14, 0.15, YawRule::CupHandle},
                            {"GlassRound", -0.14, 0.16, YawRule::Keep}};
      for (const Part& p : parts) {
        for (size_t i = 0; i < used_seats.size(); ++i) {
          const Setting& s = st[i];
          std::string_view t = p.type;
          if (t == "SpoonDessert" && !s.dessert) continue;
          double right = (t == "Cup" || t == "GlassRound") ? p.right * s.side : p.right;
          place_at_seat(items, rng, p.type, used_seats[i], s.dx, s.dy, right, p.fwd, p.rule);
          if (t == "BowlLarge") items.back().z_extra = type_info("PlateClassic28").height;
        }
      }
      // Shared items along the table's middle, between the settings.
      const std::pair<const char*, double> shared[] = {
          {"JaNougatBits", 1.28}, {"BaerenMarkeFrischeAlpenmilch38", 1.42}, {"HohesCOrange", 1.56}};
      for (const auto& [type, y] : shared) {
        if (!rng.bernoulli(0.9)) continue;
        Item it{type, -1, -0.97 + rng.normal(0, 0.02), y + rng.normal(0, 0.02),
                wrap(rng.normal(0, 0.2))};
        items.push_back(std::move(it));
      }
      break;
    }
  }
  return items;
}

// ---- acting: timeline, events and motion segments --------------------------------------

enum class Kind { Object, Surface, Hand, Other };

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Object:
      return "object";
    case Kind::Surface:
      return "surface";
    case Kind::Hand:
      return "hand";
    case Kind::Other:
      return "other";
  }
  return "other";
}

struct Entity {
  std::string id, cls;
  Kind kind;
  Pose pose;               // at t = start
  const Surface* surface;  // for kind Surface: pose and size go into EventData
  std::string raw_prefix;  // {"id":..,"class":..,"loc":{ — precomputed for RawData
};

struct Event {
  std::string id, type;
  double start, end;
  // Exactly one of the three shapes is filled.
  std::string acted, by;              // Grasping/Placing/Opening/Closing
  std::string contact_a, contact_b;   // Touching
  std::string supported, supporting;  // SupportedBy
};

struct Segment {  // entity moves from a to b during [t0, t1]
  size_t entity;
  double t0, t1;
  Pose a, b;
  double arc;     // height of the lift arc
  double jitter;  // amplitude of each of the two sinusoids per axis
  double freq[3][2], phase[3][2];
};

Pose eval(const Segment& s, double t) {
  if (t >= s.t1) return s.b;
  double tau = std::clamp((t - s.t0) / (s.t1 - s.t0), 0.0, 1.0);
  double m = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);  // minimum jerk
  double env = std::sin(kPi * tau);  // jitter vanishes where the motion starts and ends
  double j[3] = {0, 0, 0};
  if (s.jitter > 0)
    for (int ax = 0; ax < 3; ++ax)
      for (int k = 0; k < 2; ++k)
        j[ax] += s.jitter * std::sin(2 * kPi * s.freq[ax][k] * (t - s.t0) + s.phase[ax][k]);
  Pose p;
  p.x = s.a.x + (s.b.x - s.a.x) * m + env * j[0];
  p.y = s.a.y + (s.b.y - s.a.y) * m + env * j[1];
  // The arc clears the higher end by s.arc (lifting out of a drawer onto the table).
  const double h = s.arc + std::abs(s.b.z - s.a.z) / 2;
  p.z = s.a.z + (s.b.z - s.a.z) * m + 4 * h * m * (1 - m) + env * j[2];
  p.yaw = wrap(s.a.yaw + wrap(s.b.yaw - s.a.yaw) * m);
  return p;
}

std::string episode_name(Family fam, int k) {
  return fmt::format("{}_{}", family_name(fam), k);
}

class Episode {
 public:
  Episode(const GenOptions& opts, Family fam, int k)
      : rng_(splitmix64(opts.seed ^ splitmix64(static_cast<uint64_t>(fam) * 1000003ULL +
                                               static_cast<uint64_t>(k)))) {
    truth_.name = episode_name(fam, k);
    truth_.family = fam;
    truth_.start = 0.0;
    truth_.rate_hz = rng_.uniform(30.0, 90.0);
    used_ids_.insert(island_table().id);
    for (const auto& s : storage_surfaces()) used_ids_.insert(s.id);
    std::vector<Item> items = plan(opts, fam, rng_, truth_.seats);
    if (opts.seats_random) randomise(items);
    act(items);
  }

  const EpisodeTruth& truth() const { return truth_; }
  EpisodeTruth& truth() { return truth_; }

  void write_events(std::FILE* f) const;
  // Samples the segments at the frame rate; writes lines to f unless f is null.
  uint64_t write_poses(std::FILE* f) const;

 private:
  std::string new_id(const std::string& prefix) {
    for (;;) {
      std::string id = prefix + "_" + rng_.suffix();
      if (used_ids_.insert(id).second) return id;
    }
  }

  size_t add_entity(std::string id, std::string cls, Kind kind, Pose pose,
                    const Surface* surface = nullptr) {
    Entity e{std::move(id), std::move(cls), kind, pose, surface, ""};
    e.raw_prefix = fmt::format(R"({{"id":"{}","class":"{}","loc":{{)", e.id, e.cls);
    entities_.push_back(std::move(e));
    return entities_.size() - 1;
  }

  size_t surface_entity(const Surface& s) {
    for (size_t i = 0; i < entities_.size(); ++i)
      if (entities_[i].id == s.id) return i;
    return add_entity(s.id, s.cls, Kind::Surface, {s.x, s.y, s.z, s.yaw}, &s);
  }

  void event(std::string type, double start, double end, Event e) {
    e.id = new_id(type);
    e.type = std::move(type);
    e.start = start;
    e.end = end;
    events_.push_back(std::move(e));
  }

  void segment(size_t ent, double t0, double t1, Pose a, Pose b, double arc, double jitter) {
    Segment s{ent, t0, t1, a, b, arc, jitter, {}, {}};
    for (int ax = 0; ax < 3; ++ax)
      for (int k = 0; k < 2; ++k) {
        s.freq[ax][k] = k == 0 ? rng_.uniform(1.5, 2.5)
                               : rng_.uniform(3.5, 5.0);  // distinct bands: no cancelling
        s.phase[ax][k] = rng_.uniform(0, 2 * kPi);
      }
    segments_.push_back(s);
  }

  void randomise(std::vector<Item>& items) {
    const Surface& t = island_table();
    constexpr double margin = 0.05;
    for (auto& it : items) {
      it.seat = -1;
      it.x = rng_.uniform(t.x - t.size_x / 2 + margin, t.x + t.size_x / 2 - margin);
      it.y = rng_.uniform(t.y - t.size_y / 2 + margin, t.y + t.size_y / 2 - margin);
      it.yaw = rng_.uniform(-kPi, kPi);
      it.z_extra = 0;
    }
    truth_.seats.clear();
  }

  void act(const std::vector<Item>& items);

  Rng rng_;
  EpisodeTruth truth_;
  std::set<std::string> used_ids_;
  std::vector<Entity> entities_;
  std::vector<Event> events_;
  std::vector<Segment> segments_;
};

void Episode::act(const std::vector<Item>& items) {
  const Surface& table = island_table();
  surface_entity(table);
  constexpr double kGrip = 0.06;  // hand centre above the object's centre while holding it
  constexpr double kJitter = 0.005;

  struct Hand {
    size_t ent;
    Pose pose;
    bool right;
  };
  std::array<Hand, 2> hands = {
      Hand{0, {-0.25, 1.60, 1.00, 0.0}, false},
      Hand{0, {-0.25, 1.20, 1.00, 0.0}, true},
  };
  truth_.left_hand = new_id("LeftHand");
  truth_.right_hand = new_id("RightHand");
  hands[0].ent = add_entity(truth_.left_hand, "LeftHand", Kind::Hand, hands[0].pose);
  hands[1].ent = add_entity(truth_.right_hand, "RightHand", Kind::Hand, hands[1].pose);
  std::string fridge_door;  // declared when first used

  double T = truth_.start + rng_.uniform(0.5, 1.5);
  for (const Item& item : items) {
    const TypeInfo& ti = type_info(item.type);
    const StorageSpec& sp = storage_specs()[ti.storage];
    const Surface& store = storage_surfaces()[sp.surface];
    surface_entity(store);  // declared with pose and size on first use

    Pose from{round4(rng_.uniform(ti.x0, ti.x1)), round4(rng_.uniform(ti.y0, ti.y1)),
              round4(store.top() + ti.height / 2), wrap(rng_.normal(ti.yaw_mu, ti.yaw_sd))};
    double to_yaw = std::isnan(item.yaw) ? wrap(from.yaw + rng_.normal(0, 0.3)) : item.yaw;
    Pose to{round4(item.x), round4(item.y), round4(table.top() + ti.height / 2 + item.z_extra),
            to_yaw};
    std::string obj = new_id(item.type);
    const size_t obj_ent = add_entity(obj, item.type, Kind::Object, from);

    Hand& gh = hands[rng_.bernoulli(ti.p_right) ? 1 : 0];
    Hand& fh = hands[gh.right ? 0 : 1];
    auto dist = [](const Pose& a, const Pose& b) {
      return std::hypot(a.x - b.x, a.y - b.y, a.z - b.z);
    };

    // Opening: the free hand goes to the handle and pulls.
    std::string opener;
    Pose handle{}, pulled{};
    double open_end = T;
    if (sp.opener == Opener::Drawer) {
      opener = store.id;
    } else {
      if (fridge_door.empty()) {
        fridge_door = new_id("FridgeDoor");
        add_entity(fridge_door, "FridgeDoor", Kind::Other, {1.40, -1.10, 0.90, kPi / 2});
      }
      opener = fridge_door;
    }
    handle = {store.x + sp.pull * (store.size_x / 2 + 0.05), store.y, store.z + 0.10, fh.pose.yaw};
    pulled = handle;
    pulled.x += sp.pull * 0.30;
    {
      double d1 = 0.5 + dist(fh.pose, handle) / 1.3 + rng_.uniform(0, 0.2);
      double d_open = rng_.uniform(0.6, 1.0);
      segment(fh.ent, T, T + d1, fh.pose, handle, 0.05, kJitter);
      segment(fh.ent, T + d1, T + d1 + d_open, handle, pulled, 0.0, kJitter * 0.5);
      Event e;
      e.acted = opener;
      e.by = fh.ent == hands[0].ent ? truth_.left_hand : truth_.right_hand;
      event(sp.opener == Opener::Drawer ? "OpeningDrawer" : "OpeningDoor", T + d1, T + d1 + d_open,
            e);
      open_end = T + d1 + d_open;
      fh.pose = pulled;
      T = T + d1 + d_open * 0.5;  // the grasping hand sets off while the drawer slides
    }

    // Reach, grasp, lift, carry, settle, release.
    Pose grip_from = from;
    grip_from.z += kGrip;
    Pose grip_to = to;
    grip_to.z += kGrip;
    double d2 = 0.5 + dist(gh.pose, grip_from) / 1.3 + rng_.uniform(0, 0.3);
    segment(gh.ent, T, T + d2, gh.pose, grip_from, 0.08, kJitter);
    const double tg0 = std::max(T + d2, open_end + 0.05);
    const double tl = tg0 + rng_.uniform(0.10, 0.25);
    const double dc = 1.2 + dist(from, to) / 1.0 + rng_.uniform(0, 0.5);
    const double ts = tl + dc;
    const double tr = ts + rng_.uniform(0.05, 0.15);
    const double tp = tr - rng_.uniform(0.3, 0.6);
    const double arc = rng_.uniform(0.15, 0.25);
    segment(obj_ent, tl, ts, from, to, arc, kJitter);
    Segment hand_carry = segments_.back();  // same path and jitter, offset by the grip
    hand_carry.entity = gh.ent;
    hand_carry.a = grip_from;
    hand_carry.b = grip_to;
    segments_.push_back(hand_carry);
    gh.pose = grip_to;

    // Closing: the free hand pushes the drawer/door shut, then follows to the table.
    double c0 = tl + rng_.uniform(0.15, 0.30);
    double c1 = c0 + rng_.uniform(0.5, 0.8);
    segment(fh.ent, c0, c1, pulled, handle, 0.0, kJitter * 0.5);
    {
      Event e;
      e.acted = opener;
      e.by = fh.ent == hands[0].ent ? truth_.left_hand : truth_.right_hand;
      event(sp.opener == Opener::Drawer ? "ClosingDrawer" : "ClosingDoor", c0, c1, e);
    }
    Pose beside{to.x, to.y + (fh.right ? -0.22 : 0.22), table.top() + 0.25, fh.pose.yaw};
    segment(fh.ent, c1 + 0.05, ts, handle, beside, 0.05, kJitter);
    fh.pose = beside;

    const std::string& hand_id = gh.right ? truth_.right_hand : truth_.left_hand;
    {
      Event g;
      g.acted = obj;
      g.by = hand_id;
      event("GraspingSomething", tg0, tr, g);
      event("PlacingSomething", tp, tr, g);
      Event s1;
      s1.supported = obj;
      s1.supporting = store.id;
      event("SupportedBySituation", truth_.start, tg0, s1);
      Event c1e;
      c1e.contact_a = store.id;
      c1e.contact_b = obj;
      event("TouchingSituation", truth_.start, tl, c1e);
      Event c2e;
      c2e.contact_a = hand_id;
      c2e.contact_b = obj;
      event("TouchingSituation", tg0 - rng_.uniform(0.02, 0.10), tr + rng_.uniform(0.02, 0.10),
            c2e);
    }
    // Release: the hand lifts away.
    Pose away = grip_to;
    away.z += 0.12;
    const double tret = tr + 0.35;
    segment(gh.ent, tr, tret, grip_to, away, 0.0, kJitter * 0.5);
    gh.pose = away;

    PlacementTruth pt;
    pt.object = obj;
    pt.type = item.type;
    pt.storage = store.id;
    pt.from_x = from.x;
    pt.from_y = from.y;
    pt.from_z = from.z;
    pt.from_yaw = from.yaw;
    pt.destination = table.id;
    pt.to_x = to.x;
    pt.to_y = to.y;
    pt.to_z = to.z;
    pt.to_yaw = to.yaw;
    pt.hand = hand_id;
    pt.arm = gh.right ? "RIGHT" : "LEFT";
    pt.seat = item.seat;
    pt.grasp_start = tg0;
    pt.rest = tr;
    truth_.placements.push_back(std::move(pt));
    T = tret + rng_.uniform(0.1, 0.4);
  }
  truth_.end = T + rng_.uniform(1.0, 3.0);

  // Resting on the table until the end: touching from settling, supported by from (just
  // after) rest, as the logger's physics would report it.
  for (const auto& pt : truth_.placements) {
    const Segment* carry = nullptr;
    for (const auto& s : segments_)
      if (entities_[s.entity].id == pt.object) carry = &s;
    Event t;
    t.contact_a = table.id;
    t.contact_b = pt.object;
    event("TouchingSituation", carry->t1, truth_.end, t);
    Event s;
    s.supported = pt.object;
    s.supporting = table.id;
    event("SupportedBySituation", pt.rest + rng_.uniform(0.0, 0.3), truth_.end, s);
  }
  std::stable_sort(events_.begin(), events_.end(), [](const Event& a, const Event& b) {
    return a.start != b.start ? a.start < b.start : a.id < b.id;
  });
  std::stable_sort(segments_.begin(), segments_.end(),
                   [](const Segment& a, const Segment& b) { return a.t0 < b.t0; });
}

// ---- writing --------------------------------------------------------------------------

class File {
 public:
  explicit File(const std::filesystem::path& p) : path_(p.string()) {
    f_ = std::fopen(path_.c_str(), "wb");
    if (!f_)
      throw Error(Error::Kind::Internal,
                  fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
  }
  ~File() {
    if (f_) std::fclose(f_);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  std::FILE* get() const { return f_; }
  void close() {
    bool bad = std::ferror(f_) != 0;
    bad = std::fclose(f_) != 0 || bad;
    f_ = nullptr;
    if (bad) throw Error(Error::Kind::Internal, fmt::format("error writing {}", path_));
  }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
};

void put(std::FILE* f, const fmt::memory_buffer& b) {
  if (f && b.size() > 0) std::fwrite(b.data(), 1, b.size(), f);
}

void Episode::write_events(std::FILE* f) const {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out,
                 "{{\n  \"format\": \"robcog-events/1\",\n  \"episode\": \"{}\",\n"
                 "  \"kitchen\": \"{}\", \"human\": \"{}\", \"context\": \"{}\", \"table\": "
                 "\"{}\",\n  \"family\": \"{}\",\n  \"start\": {:.4f}, \"end\": {:.4f},\n"
                 "  \"entities\": [\n",
                 truth_.name, kKitchen, kHuman, kContext, kTable, family_name(truth_.family),
                 truth_.start, truth_.end);
  for (size_t i = 0; i < entities_.size(); ++i) {
    const Entity& e = entities_[i];
    fmt::format_to(out, R"(    {{"id": "{}", "class": "{}", "kind": "{}")", e.id, e.cls,
                   kind_name(e.kind));
    if (e.surface) {
      const Surface& s = *e.surface;
      fmt::format_to(
          out,
          ",\n     \"pose\": {{\"loc\": {{\"x\": {:.4f}, \"y\": {:.4f}, \"z\": {:.4f}}}, "
          "\"rot\": {{\"x\": 0, \"y\": 0, \"z\": {:.6f}, \"w\": {:.6f}}}}},\n"
          "     \"size\": {{\"x\": {:.4f}, \"y\": {:.4f}, \"z\": {:.4f}}}",
          s.x, s.y, s.z, std::sin(s.yaw / 2), std::cos(s.yaw / 2), s.size_x, s.size_y, s.size_z);
    }
    fmt::format_to(out, "}}{}\n", i + 1 < entities_.size() ? "," : "");
  }
  fmt::format_to(out, "  ],\n  \"events\": [\n");
  for (size_t i = 0; i < events_.size(); ++i) {
    const Event& e = events_[i];
    fmt::format_to(out, R"(    {{"id": "{}", "type": "{}", "start": {:.4f}, "end": {:.4f})", e.id,
                   e.type, e.start, e.end);
    if (!e.acted.empty())
      fmt::format_to(out, R"(, "objectActedOn": "{}", "performedBy": "{}")", e.acted, e.by);
    if (!e.contact_a.empty())
      fmt::format_to(out, R"(, "inContact": ["{}", "{}"])", e.contact_a, e.contact_b);
    if (!e.supported.empty())
      fmt::format_to(out, R"(, "isSupported": "{}", "isSupporting": "{}")", e.supported,
                     e.supporting);
    fmt::format_to(out, "}}{}\n", i + 1 < events_.size() ? "," : "");
  }
  fmt::format_to(out, "  ]\n}}\n");
  put(f, b);
}

uint64_t Episode::write_poses(std::FILE* f) const {
  const double dt = 1.0 / truth_.rate_hz;
  const auto frames = static_cast<int64_t>(std::floor((truth_.end - truth_.start) / dt)) + 1;
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  uint64_t samples = 0;
  const bool emit = f != nullptr;  // without a file, only count
  // Poses as printed (1e-4 m, 1e-6 quaternion); an entity whose printed pose equals its
  // last logged one has not moved and is not logged.
  using Quant = std::array<int64_t, 5>;
  auto quant = [](const Pose& p) {
    return Quant{std::llround(p.x * 1e4), std::llround(p.y * 1e4), std::llround(p.z * 1e4),
                 std::llround(std::sin(p.yaw / 2) * 1e6), std::llround(std::cos(p.yaw / 2) * 1e6)};
  };
  std::vector<Quant> last(entities_.size());
  // q / 10^dec in fixed notation, as fmt's {:.<dec>f} would print it, but without going
  // through floating point (this is the generator's hot loop).
  auto fixed = [&b](int64_t q, int dec) {
    char tmp[32];
    int n = 0;
    const bool neg = q < 0;
    uint64_t u = neg ? static_cast<uint64_t>(-q) : static_cast<uint64_t>(q);
    for (int i = 0; i < dec; ++i, u /= 10) tmp[n++] = static_cast<char>('0' + u % 10);
    tmp[n++] = '.';
    do {
      tmp[n++] = static_cast<char>('0' + u % 10);
      u /= 10;
    } while (u);
    if (neg) tmp[n++] = '-';
    while (n) b.push_back(tmp[--n]);
  };
  auto sample = [&](size_t ent, const Quant& q, bool first) {
    ++samples;
    last[ent] = q;
    if (!emit) return;
    if (!first) b.push_back(',');
    b.append(entities_[ent].raw_prefix);
    b.append(std::string_view(R"("x":)"));
    fixed(q[0], 4);
    b.append(std::string_view(R"(,"y":)"));
    fixed(q[1], 4);
    b.append(std::string_view(R"(,"z":)"));
    fixed(q[2], 4);
    b.append(std::string_view(R"(},"rot":{"x":0,"y":0,"z":)"));
    fixed(q[3], 6);
    b.append(std::string_view(R"(,"w":)"));
    fixed(q[4], 6);
    b.append(std::string_view("}}"));
  };
  // Frame 0: everything, so every entity has an initial pose.
  if (emit) fmt::format_to(out, R"({{"timestamp":{:.6f},"entities":[)", truth_.start);
  for (size_t i = 0; i < entities_.size(); ++i) sample(i, quant(entities_[i].pose), i == 0);
  if (emit) b.append(std::string_view("]}\n"));

  size_t next = 0;
  std::vector<const Segment*> active, pick;
  std::vector<std::pair<size_t, Quant>> moved;
  for (int64_t i = 1; i < frames; ++i) {
    const double t = truth_.start + static_cast<double>(i) * dt;
    const double prev = truth_.start + static_cast<double>(i - 1) * dt;
    while (next < segments_.size() && segments_[next].t0 < t) active.push_back(&segments_[next++]);
    // A segment is sampled from its first frame after t0 up to its first frame at or
    // after t1 (which logs the end pose exactly); then it is done.
    std::erase_if(active, [&](const Segment* s) { return prev >= s->t1; });
    if (active.empty()) continue;
    pick.clear();
    for (const Segment* s : active) {  // one sample per entity: the latest-started segment
      auto it = std::find_if(pick.begin(), pick.end(),
                             [&](const Segment* p) { return p->entity == s->entity; });
      if (it == pick.end())
        pick.push_back(s);
      else if (s->t0 > (*it)->t0)
        *it = s;
    }
    std::sort(pick.begin(), pick.end(),
              [](const Segment* a, const Segment* c) { return a->entity < c->entity; });
    moved.clear();
    for (const Segment* s : pick) {
      Quant q = quant(eval(*s, t));
      if (q != last[s->entity]) moved.emplace_back(s->entity, q);
    }
    if (moved.empty()) continue;
    if (emit) fmt::format_to(out, R"({{"timestamp":{:.6f},"entities":[)", t);
    for (size_t k = 0; k < moved.size(); ++k) sample(moved[k].first, moved[k].second, k == 0);
    if (!emit) continue;
    b.append(std::string_view("]}\n"));
    if (b.size() > (1u << 20)) {
      put(f, b);
      b.clear();
    }
  }
  put(f, b);
  return samples;
}

GroundTruth run(const GenOptions& opts, bool write) {
  if (opts.episodes < 1) throw Error(Error::Kind::Usage, "--episodes must be at least 1");
  std::filesystem::path dir(opts.out_dir);
  if (write) {
    if (opts.out_dir.empty()) throw Error(Error::Kind::Usage, "--out is required");
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec)
      throw Error(Error::Kind::Internal,
                  fmt::format("cannot create {}: {}", opts.out_dir, ec.message()));
  }
  GroundTruth gt;
  gt.options = opts;
  const auto counts = family_counts(opts.episodes);
  gt.episodes.reserve(static_cast<size_t>(opts.episodes));
  for (size_t fi = 0; fi < kFamilies.size(); ++fi) {
    for (int k = 1; k <= counts[fi]; ++k) {
      Episode ep(opts, kFamilies[fi], k);
      if (write) {
        File ev(dir / fmt::format("EventData_{}.json", ep.truth().name));
        ep.write_events(ev.get());
        ev.close();
        File raw(dir / fmt::format("RawData_{}.json", ep.truth().name));
        ep.truth().samples = ep.write_poses(raw.get());
        raw.close();
        gt.files += 2;
      } else {
        ep.truth().samples = ep.write_poses(nullptr);
      }
      gt.samples += ep.truth().samples;
      gt.episodes.push_back(std::move(ep.truth()));
      if (opts.progress) opts.progress(static_cast<int>(gt.episodes.size()), opts.episodes);
    }
  }
  return gt;
}

}  // namespace

GroundTruth generate(const GenOptions& opts) {
  return run(opts, true);
}

GroundTruth ground_truth(const GenOptions& opts) {
  return run(opts, false);
}

std::vector<std::string> episode_names(int n) {
  std::vector<std::string> out;
  const auto counts = family_counts(n);
  for (size_t fi = 0; fi < kFamilies.size(); ++fi)
    for (int k = 1; k <= counts[fi]; ++k) out.push_back(episode_name(kFamilies[fi], k));
  return out;
}

}  // namespace placekb::generator
