// Helpers for the fault tests: run the placekb binary as a child process, and read a
// store's per-episode content for "only whole episodes" checks.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <fmt/format.h>

#include "db/store.h"
#include "tests/test_support.h"

extern char** environ;

namespace placekb::test {

inline const std::string kPlacekbExe = std::string(PLACEKB_BUILD_DIR) + "/placekb";

// Starts argv[0] with argv; stdout and stderr go to out_file. Returns the pid.
inline pid_t spawn(const std::vector<std::string>& argv, const std::string& out_file) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  REQUIRE(rc == 0);
  return pid;
}

// Waits for pid; the exit code, or 128 + signal.
inline int wait_for(pid_t pid) {
  int st = 0;
  REQUIRE(waitpid(pid, &st, 0) == pid);
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  return 128 + WTERMSIG(st);
}

inline int run(const std::vector<std::string>& argv, const std::string& out_file) {
  return wait_for(spawn(argv, out_file));
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Per episode name: entities, events, participants, pose samples, placements.
using EpisodeCounts = std::tuple<int64_t, int64_t, int64_t, int64_t, int64_t>;

inline std::string str(const EpisodeCounts& c) {
  auto [a, b, d, e, f] = c;
  return fmt::format("entities {} events {} participants {} samples {} placements {}", a, b, d, e,
                     f);
}

inline std::map<std::string, EpisodeCounts> episode_counts(const db::Store& s) {
  std::map<std::string, EpisodeCounts> out;
  auto q = s.prepare(
      "SELECT name,"
      " (SELECT count(*) FROM entities WHERE episode_id = e.id),"
      " (SELECT count(*) FROM events WHERE episode_id = e.id),"
      " (SELECT count(*) FROM event_participants p JOIN events v ON p.event_pk = v.pk"
      "   WHERE v.episode_id = e.id),"
      " (SELECT coalesce(sum(c.n), 0) FROM pose_chunks c JOIN entities n ON c.entity_pk = n.pk"
      "   WHERE n.episode_id = e.id),"
      " (SELECT count(*) FROM placements WHERE episode_id = e.id)"
      " FROM episodes e");
  while (q.step()) out[q.text(0)] = {q.int64(1), q.int64(2), q.int64(3), q.int64(4), q.int64(5)};
  return out;
}

// The counts without placements: ingest_paths (the API) does not extract placements, the
// CLI does, so API-made references compare on the episode's own rows only.
inline std::map<std::string, std::string> without_placements(
    const std::map<std::string, EpisodeCounts>& m) {
  std::map<std::string, std::string> out;
  for (auto [name, c] : m) {
    std::get<4>(c) = 0;
    out[name] = str(c);
  }
  return out;
}

// Rows that belong to no episode: what a half-written episode would leave behind.
inline int64_t orphans(const db::Store& s) {
  auto q = s.prepare(
      "SELECT (SELECT count(*) FROM entities WHERE episode_id NOT IN (SELECT id FROM episodes))"
      " + (SELECT count(*) FROM events WHERE episode_id NOT IN (SELECT id FROM episodes))"
      " + (SELECT count(*) FROM pose_chunks WHERE entity_pk NOT IN (SELECT pk FROM entities))"
      " + (SELECT count(*) FROM placements WHERE episode_id IS NOT NULL"
      "    AND episode_id NOT IN (SELECT id FROM episodes))");
  REQUIRE(q.step());
  return q.int64(0);
}

inline std::string integrity(const db::Store& s) {
  auto q = s.prepare("PRAGMA integrity_check");
  std::string all;
  while (q.step()) all += q.text(0);
  return all;
}

// The store after a run that was cut short (killed, interrupted): sound, no row of a
// missing episode, and every episode it holds whole, exactly as in `reference` (an
// episode's entities, events, participants, pose samples and placements all land in its
// one transaction). Returns the episodes it holds.
inline std::map<std::string, EpisodeCounts> check_whole_episodes(
    const db::Store& s, const std::map<std::string, EpisodeCounts>& reference) {
  CHECK(integrity(s) == "ok");
  CHECK(orphans(s) == 0);
  auto got = episode_counts(s);
  for (const auto& [name, counts] : got) {
    INFO("episode " << name);
    REQUIRE(reference.count(name) == 1);
    CHECK(str(counts) == str(reference.at(name)));
  }
  return got;
}

}  // namespace placekb::test
