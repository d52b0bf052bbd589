// The session report's comparison with the patient's previous session: its key metrics in the
// mode most of this session's reaches were in, beside the last earlier session with reaches in
// that mode, with the change in words (better, worse, about the same).
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "db/store.hpp"

namespace bead::server {

struct SessionComparison {
  std::string mode;         // "active", ...; empty: this session has no analysed reaches
  nlohmann::json current;   // the medians of this session's reaches in `mode`
  nlohmann::json previous;  // of the previous session's; null when there is none
  db::SessionRecord previous_session;
  double current_success = -1.0;  // share of reaches reached; -1: none done
  double previous_success = -1.0;
};

// `sessions` the patient's, newest first (Store::list_sessions_for_patient), and `trials_of`
// the stored trials of one of them; `current` is one of `sessions`.
SessionComparison compare_with_previous(
    const db::SessionRecord& current, const std::vector<db::TrialRow>& current_trials,
    const std::vector<db::SessionRecord>& sessions,
    const std::function<std::vector<db::TrialRow>(std::int64_t)>& trials_of);

// The report's section: a table of the key metrics, this session, the previous one and the
// change; a sentence instead when there is nothing to compare.
std::string comparison_section(const SessionComparison& comparison);

}  // namespace bead::server
