#include "platform/explore/evaluation_cache.hpp"

#include "sw/scenario/config_object.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace rheosim::explore {

namespace fs = std::filesystem;

EvaluationCache::EvaluationCache(std::string dir, std::vector<std::string> command, int jobs,
                                 char prefix)
    : dir_(std::move(dir)), command_(std::move(command)), prefix_(prefix), pool_(jobs) {
  fs::create_directories(dir_);
}

std::string EvaluationCache::dir_of(const Settings& settings,
                                    const std::vector<std::string>& extra) const {
  nlohmann::json canonical = nlohmann::json::object();
  for (const auto& [k, v] : settings)
    canonical[k] = v;
  std::string text = canonical.dump();
  // Extra arguments join the identity only when given, so ids of plain runs stay as they were.
  if (!extra.empty()) text += nlohmann::json(extra).dump();
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bits
  for (unsigned char c : text)
    h = (h ^ c) * 1099511628211ull;
  char id[24];
  std::snprintf(id, sizeof id, "%c%016llx", prefix_, static_cast<unsigned long long>(h));
  return (fs::path(dir_) / id).string();
}

const Evaluation* EvaluationCache::find(const Settings& settings,
                                        const std::vector<std::string>& extra) const {
  const auto it = cache_.find(dir_of(settings, extra));
  return it == cache_.end() || !it->second.done ? nullptr : &it->second;
}

void EvaluationCache::evaluate(const Settings& settings, Then then,
                               const std::vector<std::string>& extra, const RunVariant& variant) {
  const std::string dir = dir_of(settings, extra);
  Evaluation& e = cache_[dir];
  e.dir = dir;
  if (e.done) return then(e);
  std::vector<Then>& waiting = waiting_[dir];
  waiting.push_back(std::move(then));
  if (waiting.size() > 1) return;
  auto finish = [this, dir](int code, double seconds, bool ran) {
    Evaluation& done = cache_[dir];
    done.done = true;
    done.ran = ran;
    done.report = read_json_file_or_null((fs::path(dir) / "report.json").string());
    if (!done.ok())
      done.error = done.report.is_object()
                       ? done.report.value("error", "run failed")
                       : "run failed (exit code " + std::to_string(code) +
                             "): " + log_tail((fs::path(dir) / "log.txt").string());
    if (ran && on_ran_) on_ran_(done, seconds);
    std::vector<Then> callers;
    callers.swap(waiting_[dir]);
    for (Then& c : callers)
      c(done);
  };
  // A run stopped by a signal (Ctrl-C on the search) left an "interrupted" report: it runs
  // again, as one killed before it wrote any; so does one that does not answer this question.
  const fs::path report = fs::path(dir) / "report.json";
  if (fs::exists(report)) {
    const nlohmann::json earlier = read_json_file_or_null(report.string());
    const bool interrupted = earlier.is_object() && earlier.value("status", "") == "interrupted";
    if (!interrupted && (!variant.reusable || variant.reusable(earlier)))
      return finish(0, 0.0, false);
    std::error_code ec;
    fs::remove(report, ec);
  }
  fs::create_directories(dir);
  std::vector<std::string> args = command_;
  args.insert(args.end(), {"-q", "--out", dir});
  args.insert(args.end(), extra.begin(), extra.end());
  args.insert(args.end(), variant.args.begin(), variant.args.end());
  for (const auto& [k, v] : settings)
    args.push_back("--set"), args.push_back(k + "=" + v.dump());
  ++runs_;
  pool_.submit(args, (fs::path(dir) / "log.txt").string(),
               [finish](int code, double seconds) { finish(code, seconds, true); });
}

}  // namespace rheosim::explore
