#include "server/cli/reanalyze_command.hpp"

#include <iostream>
#include <vector>

#include "engine/analysis/trial_analysis.hpp"
#include "server/http/http_types.hpp"
#include "server/json/analysis_json.hpp"
#include "server/json/device_config_json.hpp"
#include "server/json/plan_json.hpp"

namespace bead::server {
namespace {

engine::Result<int> reanalyze_session(db::Store& store, const db::SessionRecord& session, bool all,
                                      const engine::RobotConfig& robot) {
  auto rows = store.list_trials(session.id);
  if (!rows) return rows.error();
  std::vector<engine::TrialRecord> stale;
  for (const auto& row : *rows)
    if (all || row.analysis_version < engine::kAnalysisVersion) stale.push_back(row.trial);
  if (stale.empty()) return 0;
  auto plan =
      load_plan_json(nlohmann::json::parse(session.plan_json, nullptr, false), "plan", robot);
  if (!plan) return plan.error();
  engine::TrialAnalyzer analyzer(plan->schedule);

  std::vector<std::pair<std::int32_t, std::string>> results;
  std::size_t next = 0;
  // Analyse every trial before `limit` (the samples of later trials have begun).
  auto flush = [&](std::int32_t limit) {
    for (; next < stale.size() && stale[next].index < limit; ++next) {
      const engine::TrialMetrics metrics = analyzer.analyze(stale[next]);
      // A trial without stored samples keeps what it has.
      if (!metrics.movement && metrics.movement.error().code == engine::ErrorCode::no_samples)
        continue;
      results.emplace_back(stale[next].index, dump_json(trial_metrics_to_json(metrics)));
    }
  };
  auto streamed = store.for_each_sample(session.id, [&](const engine::Sample& s) {
    if (s.trial_index >= 0) flush(s.trial_index);
    // Only the samples of the trials to recompute are kept.
    if (next < stale.size() && s.trial_index == stale[next].index) analyzer.add(s);
  });
  if (!streamed) return streamed.error();
  flush(INT32_MAX);
  for (const auto& [index, metrics] : results) {
    if (auto st = store.set_trial_metrics(session.id, index, metrics, engine::kAnalysisVersion);
        !st)
      return st.error();
  }
  return static_cast<int>(results.size());
}

}  // namespace

engine::Result<ReanalyzeCounts> reanalyze(db::Store& store, const ReanalyzeOptions& options,
                                          const engine::RobotConfig& robot) {
  std::vector<db::SessionRecord> sessions;
  if (options.session_id) {
    auto s = store.get_session(*options.session_id);
    if (!s) return s.error();
    sessions.push_back(std::move(*s));
  } else {
    auto patients = store.list_patients();
    if (!patients) return patients.error();
    for (const auto& p : *patients) {
      auto list = store.list_sessions_for_patient(p.id);
      if (!list) return list.error();
      for (auto& s : *list) sessions.push_back(std::move(s));
    }
  }
  ReanalyzeCounts counts;
  for (const auto& s : sessions) {
    if (!engine::is_terminal(s.state)) continue;  // still recording
    auto n = reanalyze_session(store, s, options.all, robot);
    if (!n) {
      // One session's problem (e.g. a plan this build refuses) does not stop the others.
      std::cerr << "bead reanalyze: session " << s.id << ": " << n.error().message << "\n";
      ++counts.failed;
      continue;
    }
    if (*n > 0) ++counts.sessions;
    counts.trials += *n;
  }
  return counts;
}

int run_reanalyze(const ReanalyzeOptions& options) {
  engine::SessionConfig device;
  if (auto read = read_device_config(options.device_path, device); !read) {
    std::cerr << "bead reanalyze: " << read.error().message << "\n";
    return 2;
  }
  db::OpenOptions open;
  open.create_if_missing = false;
  auto store = db::Store::open(options.db_path, open);
  if (!store) {
    std::cerr << "bead reanalyze: cannot open " << options.db_path << ": " << store.error().message
              << "\n";
    return 2;
  }
  auto counts = reanalyze(*store, options, device.robot);
  if (!counts) {
    std::cerr << "bead reanalyze: " << counts.error().message << "\n";
    return 2;
  }
  std::cout << "reanalysed " << counts->trials << " trial(s) of " << counts->sessions
            << " session(s) with analysis version " << engine::kAnalysisVersion;
  if (counts->failed > 0) std::cout << "; " << counts->failed << " session(s) failed";
  std::cout << "\n";
  return counts->failed > 0 ? 1 : 0;
}

Command add_reanalyze_command(CLI::App& bead) {
  return make_command<ReanalyzeOptions>(
      bead, "reanalyze", "Recompute stored trials' metrics with the current analysis version",
      [](CLI::App& app, ReanalyzeOptions& o) {
        app.add_option("--db", o.db_path, "SQLite database file")->capture_default_str();
        app.add_option("--session", o.session_id, "Only this session");
        app.add_flag("--all", o.all, "Also trials already at the current version");
        app.add_option("--device", o.device_path,
                       "Device JSON file the server runs with (docs/api.md \"Device\")");
      },
      run_reanalyze);
}

}  // namespace bead::server
