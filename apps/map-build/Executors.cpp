#include "Executors.h"

#include "Interrupt.h"
#include "Planner.h"
#include "TilePlan.h"
#include "TileSteps.h"

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <spawn.h>
#include <sstream>
#include <stdexcept>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char** environ;

namespace rangemap::app {
namespace {

namespace fs = std::filesystem;

std::string selfExecutable() { return fs::read_symlink("/proc/self/exe").string(); }

/// Starts `args` with its output appended to `log`; returns its process id.
pid_t spawnLogged(const std::vector<std::string>& args, const std::string& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + args[0] + ": " + std::strerror(rc));
  return pid;
}

/// Runs a command (looked up on PATH) and returns what it wrote to stdout; throws with what it
/// wrote to stderr (kept in `log`) when it fails.
std::string runCommand(const std::vector<std::string>& args, const std::string& log) {
  const std::string out = log + ".stdout";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot run " + args[0] + ": " + std::strerror(rc) + " (is Slurm's client installed?)");
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::ifstream in(out);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  std::error_code ec;
  fs::remove(out, ec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::ifstream err(log);
    throw std::runtime_error(args[0] + " failed: " + std::string((std::istreambuf_iterator<char>(err)), {}));
  }
  return text;
}

std::string defaultPlanDir(const MapBuildConfig& c) { return fs::absolute(c.outputs.front() + ".tiles").string(); }

/// The groups whose tiles lack a fragment.
std::vector<int> unbuiltGroups(const std::string& dir) {
  const TilePlan plan = loadPlan(dir);
  std::vector<int> out;
  for (const PlannedTile& t : plan.tiles) {
    for (std::size_t k = 0; k < plan.config.outputs.size(); ++k) {
      if (!fs::exists(plan_files::fragment(dir, k, t.tile))) {
        if (std::find(out.begin(), out.end(), t.group) == out.end()) out.push_back(t.group);
        break;
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// The tile jobs as processes, `workers` at a time, each with its share of the threads.
/// `largest_rss` gets the largest peak resident size of a tile job (bytes).
int runLocalTiles(const std::string& dir, const TilePlan& plan, int workers, int threads, bool quiet, std::size_t& largest_rss) {
  const std::string exe = selfExecutable();
  fs::create_directories(plan_files::logs(dir));
  std::vector<int> pending = unbuiltGroups(dir);
  std::vector<std::pair<pid_t, int>> running;
  std::vector<int> failed;
  std::reverse(pending.begin(), pending.end());
  const int per_job = std::max(1, threads / std::max(1, std::min<int>(workers, int(pending.size()))));
  while (!pending.empty() || !running.empty()) {
    while (!pending.empty() && int(running.size()) < workers && !interrupted()) {
      const int g = pending.back();
      pending.pop_back();
      const std::string log = (fs::path(plan_files::logs(dir)) / ("tile-" + std::to_string(g) + ".log")).string();
      running.emplace_back(spawnLogged({exe, "tile", dir, "--group", std::to_string(g), "--threads", std::to_string(per_job), "-q"}, log), g);
    }
    if (running.empty()) break;
    int status = 0;
    struct rusage usage {};
    const pid_t done = wait4(-1, &status, 0, &usage);
    if (done < 0) {
      if (errno != EINTR) break;
      if (interrupted()) {
        for (const auto& [pid, g] : running) kill(pid, SIGTERM);
      }
      continue;
    }
    const auto it = std::find_if(running.begin(), running.end(), [&](const auto& r) { return r.first == done; });
    if (it == running.end()) continue;
    largest_rss = std::max(largest_rss, std::size_t(usage.ru_maxrss) * 1024);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) failed.push_back(it->second);
    running.erase(it);
  }
  if (interrupted()) return 1;
  for (int g : failed) {
    std::fprintf(stderr, "map-build: tile job of group %d failed (log: %s/tile-%d.log)\n", g, plan_files::logs(dir).c_str(), g);
  }
  if (!quiet && failed.empty()) std::fprintf(stderr, "map-build: %d tile groups built\n", plan.groups);
  return failed.empty() ? 0 : 1;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// What a local tiled run reports (--stats, and a line on stderr).
void reportLocalRun(const MapBuildConfig& config, const TilePlan& plan, const std::array<double, 3>& seconds, std::size_t largest_rss) {
  struct rusage self {};
  getrusage(RUSAGE_SELF, &self);
  const nlohmann::json stats = {{"executor", "local"},
                                {"input", config.input},
                                {"outputs", plan.config.outputs},
                                {"tile_depth", plan.tile_depth},
                                {"groups", plan.groups},
                                {"tiles", plan.tiles.size()},
                                {"frames", plan.frames.size()},
                                {"seconds", {{"plan", seconds[0]}, {"tiles", seconds[1]}, {"merge", seconds[2]}, {"total", seconds[0] + seconds[1] + seconds[2]}}},
                                {"largest_tile_job_peak_rss_bytes", largest_rss},
                                {"plan_and_merge_peak_rss_bytes", std::size_t(self.ru_maxrss) * 1024},
                                {"plan", plan.plan_summary},
                                {"config", plan.config.toJson()}};
  if (!config.stats.empty()) {
    const std::string text = stats.dump(2) + "\n";
    writeFileAtomically(config.stats, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  }
  if (!config.quiet) {
    std::fprintf(stderr, "map-build: %zu frames, %zu tiles in %d groups: plan %.2f s, tiles %.2f s, merge %.2f s; largest tile job %.0f MB\n",
                 plan.frames.size(), plan.tiles.size(), plan.groups, seconds[0], seconds[1], seconds[2], double(largest_rss) / 1e6);
  }
}

int runLocal(const MapBuildConfig& config, const std::string& dir) {
  const int hardware = int(std::max(1u, std::thread::hardware_concurrency()));
  const int workers = config.tiling.workers > 0 ? config.tiling.workers : hardware;
  MapBuildConfig c = config;
  if (c.tiling.groups == 0) c.tiling.groups = workers;
  std::array<double, 3> seconds{};
  auto start = std::chrono::steady_clock::now();
  if (const int rc = runPlan(c, dir); rc != 0) return rc;
  const TilePlan plan = loadPlan(dir);
  seconds[0] = secondsSince(start), start = std::chrono::steady_clock::now();
  std::size_t largest_rss = 0;
  if (const int rc = runLocalTiles(dir, plan, workers, config.threads > 0 ? config.threads : hardware, config.quiet, largest_rss); rc != 0) {
    std::fprintf(stderr, "map-build: no output written; the plan stays in %s (the same command builds only what is missing)\n", dir.c_str());
    return rc;
  }
  seconds[1] = secondsSince(start), start = std::chrono::steady_clock::now();
  if (const int rc = runMerge(dir, config.quiet); rc != 0) return rc;
  seconds[2] = secondsSince(start);
  reportLocalRun(config, plan, seconds, largest_rss);
  return 0;
}

// ---- Slurm --------------------------------------------------------------------------------

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

std::string submit(const MapBuildConfig& c, const std::string& dir, std::vector<std::string> options, const std::string& command) {
  std::vector<std::string> args = {"sbatch", "--parsable"};
  args.insert(args.end(), options.begin(), options.end());
  args.insert(args.end(), c.tiling.sbatch.begin(), c.tiling.sbatch.end());
  args.push_back("--wrap=" + command);
  std::string id = runCommand(args, (fs::path(plan_files::logs(dir)) / "sbatch.log").string());
  id = id.substr(0, id.find_first_of(";\n"));
  if (id.empty()) throw std::runtime_error("sbatch gave no job id");
  return id;
}

bool anyQueued(const std::vector<std::string>& ids, const std::string& dir) {
  std::string list;
  for (const std::string& id : ids) list += (list.empty() ? "" : ",") + id;
  for (int attempt = 0;; ++attempt) {
    try {
      return !runCommand({"squeue", "-h", "-o", "%i", "-j", list}, (fs::path(plan_files::logs(dir)) / "squeue.log").string()).empty();
    } catch (const std::runtime_error&) {
      // squeue refuses ids it has forgotten (they are done), or the controller is busy: asked
      // again before the jobs are taken as done.
      if (attempt == 2) return false;
      std::this_thread::sleep_for(std::chrono::seconds(1));
    }
  }
}

int runSlurm(const MapBuildConfig& config, const std::string& dir) {
  MapBuildConfig c = withAbsolutePaths(config);
  if (c.tiling.groups == 0) c.tiling.groups = 8;
  checkTileable(c);
  fs::create_directories(plan_files::logs(dir));
  const nlohmann::json request = {{"config", c.toJson()}, {"tile_depth", c.tiling.tile_depth}, {"groups", c.tiling.groups}};
  const std::string text = request.dump(2) + "\n";
  writeFileAtomically(plan_files::request(dir), std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  const auto submitted = fs::file_time_type::clock::now();
  const std::string exe = quoted(selfExecutable()), qdir = quoted(dir), logs = plan_files::logs(dir);
  const std::string plan = submit(c, dir, {"--job-name=map-build-plan", "--output=" + logs + "/plan-%j.log"}, exe + " plan --request " + qdir);
  std::string array = "--array=0-" + std::to_string(c.tiling.groups - 1);
  if (c.tiling.max_parallel > 0) array += "%" + std::to_string(c.tiling.max_parallel);
  const std::string tiles = submit(c, dir,
                                   {"--job-name=map-build-tile", array, "--dependency=afterok:" + plan, "--kill-on-invalid-dep=yes",
                                    "--output=" + logs + "/tile-%A_%a.log"},
                                   exe + " tile " + qdir + " -q");
  const std::string merge = submit(c, dir,
                                   {"--job-name=map-build-merge", "--dependency=afterok:" + tiles, "--kill-on-invalid-dep=yes",
                                    "--output=" + logs + "/merge-%j.log"},
                                   exe + " merge " + qdir);
  if (!c.quiet) std::fprintf(stderr, "map-build: submitted plan %s, tiles %s (%d tasks), merge %s\n", plan.c_str(), tiles.c_str(), c.tiling.groups, merge.c_str());
  while (anyQueued({plan, tiles, merge}, dir)) {
    if (interrupted()) {
      runCommand({"scancel", plan, tiles, merge}, (fs::path(logs) / "scancel.log").string());
      std::fprintf(stderr, "map-build: interrupted: jobs cancelled; no output written\n");
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  if (!fs::exists(plan_files::plan(dir))) {
    std::fprintf(stderr, "map-build: the plan job %s failed (log: %s/plan-%s.log)\n", plan.c_str(), logs.c_str(), plan.c_str());
    return 1;
  }
  const std::vector<int> failed = unbuiltGroups(dir);
  for (int g : failed) std::fprintf(stderr, "map-build: tile task %s_%d failed (log: %s/tile-%s_%d.log)\n", tiles.c_str(), g, logs.c_str(), tiles.c_str(), g);
  bool written = failed.empty();
  for (const std::string& out : c.outputs) {
    written = written && fs::exists(out) && fs::last_write_time(out) >= submitted;
  }
  if (!written) {
    if (failed.empty()) std::fprintf(stderr, "map-build: the merge job %s failed (log: %s/merge-%s.log)\n", merge.c_str(), logs.c_str(), merge.c_str());
    std::fprintf(stderr, "map-build: the plan stays in %s (the same command builds only what is missing)\n", dir.c_str());
    return 1;
  }
  if (!c.quiet) {
    for (const std::string& out : c.outputs) std::fprintf(stderr, "map-build: wrote %s\n", out.c_str());
  }
  return 0;
}

/// Removes what a tiled build wrote into the plan folder, and the folder once empty: a folder the
/// user named may hold other files, which stay.
void removePlanFolder(const std::string& dir) {
  std::error_code ec;
  for (const std::string& p : {plan_files::plan(dir), plan_files::request(dir)}) fs::remove(p, ec);
  for (const char* sub : {"fragments", "logs"}) fs::remove_all(fs::path(dir) / sub, ec);
  fs::remove(dir, ec);  // only when empty
}

}  // namespace

int runTiled(MapBuildConfig config) {
  catchInterrupts();
  const std::string dir = config.tiling.plan_dir.empty() ? defaultPlanDir(config) : fs::absolute(config.tiling.plan_dir).string();
  const int rc = config.tiling.executor == "slurm" ? runSlurm(config, dir) : runLocal(config, dir);
  if (rc == 0 && !config.tiling.keep_plan) removePlanFolder(dir);
  return rc;
}

}  // namespace rangemap::app
