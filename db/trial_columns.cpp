#include "db/trial_columns.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <string_view>

#include "engine/therapy/plan.hpp"

namespace bead::db {
namespace {

using engine::TrialRecord;

struct TrialColumn {
  std::string_view name;
  void (*bind)(Statement&, int parameter, const TrialRow&);
  bool (*read)(const Statement&, int column, TrialRow&);  // false: a value it does not know
};

template <auto Member>
constexpr TrialColumn real(std::string_view name) {
  return {name, [](Statement& s, int i, const TrialRow& r) { s.bind_double(i, r.trial.*Member); },
          [](const Statement& s, int i, TrialRow& r) {
            r.trial.*Member = s.column_double(i);
            return true;
          }};
}

template <auto Member>
constexpr TrialColumn integer(std::string_view name) {
  return {name, [](Statement& s, int i, const TrialRow& r) { s.bind_int64(i, r.trial.*Member); },
          [](const Statement& s, int i, TrialRow& r) {
            r.trial.*Member = static_cast<std::int32_t>(s.column_int64(i));
            return true;
          }};
}

template <auto Member>
constexpr TrialColumn flag(std::string_view name) {
  return {name, [](Statement& s, int i, const TrialRow& r) { s.bind_bool(i, r.trial.*Member); },
          [](const Statement& s, int i, TrialRow& r) {
            r.trial.*Member = s.column_int64(i) != 0;
            return true;
          }};
}

// One coordinate of a point of the trial (from, target).
template <auto Member, int Axis>
constexpr TrialColumn coordinate(std::string_view name) {
  return {name,
          [](Statement& s, int i, const TrialRow& r) { s.bind_double(i, (r.trial.*Member)(Axis)); },
          [](const Statement& s, int i, TrialRow& r) {
            (r.trial.*Member)(Axis) = s.column_double(i);
            return true;
          }};
}

// An enum stored by its name.
template <auto Member, auto Parse>
constexpr TrialColumn named(std::string_view name) {
  return {name,
          [](Statement& s, int i, const TrialRow& r) {
            s.bind_text(i, engine::to_string(r.trial.*Member));
          },
          [](const Statement& s, int i, TrialRow& r) {
            return Parse(s.column_text(i), r.trial.*Member);
          }};
}

// A number that older rows do not have: NULL reads as NaN, and NaN is written as NULL.
template <auto Member>
constexpr TrialColumn optional_real(std::string_view name) {
  return {name,
          [](Statement& s, int i, const TrialRow& r) {
            const double v = r.trial.*Member;
            if (std::isnan(v)) {
              s.bind_null(i);
            } else {
              s.bind_double(i, v);
            }
          },
          [](const Statement& s, int i, TrialRow& r) {
            r.trial.*Member =
                s.column_is_null(i) ? std::numeric_limits<double>::quiet_NaN() : s.column_double(i);
            return true;
          }};
}

constexpr std::array kColumns = {
    TrialColumn{"session_id",
                [](Statement& s, int i, const TrialRow& r) { s.bind_int64(i, r.session_id); },
                [](const Statement& s, int i, TrialRow& r) {
                  r.session_id = s.column_int64(i);
                  return true;
                }},
    integer<&TrialRecord::index>("idx"),
    integer<&TrialRecord::exercise_index>("exercise_index"),
    integer<&TrialRecord::repetition>("repetition"),
    flag<&TrialRecord::is_return>("is_return"),
    coordinate<&TrialRecord::from, 0>("from_x"),
    coordinate<&TrialRecord::from, 1>("from_y"),
    coordinate<&TrialRecord::from, 2>("from_z"),
    coordinate<&TrialRecord::target, 0>("target_x"),
    coordinate<&TrialRecord::target, 1>("target_y"),
    coordinate<&TrialRecord::target, 2>("target_z"),
    real<&TrialRecord::start_s>("start_s"),
    real<&TrialRecord::end_s>("end_s"),
    real<&TrialRecord::planned_duration_s>("planned_duration_s"),
    real<&TrialRecord::movement_time_s>("movement_time_s"),
    real<&TrialRecord::rms_hand_bead_m>("rms_hand_bead_m"),
    real<&TrialRecord::max_hand_bead_m>("max_hand_bead_m"),
    real<&TrialRecord::endpoint_error_m>("endpoint_error_m"),
    real<&TrialRecord::peak_speed_m_per_s>("peak_speed_m_per_s"),
    flag<&TrialRecord::completed>("completed"),
    named<&TrialRecord::kind, engine::exercise_kind_from_string>("kind"),
    named<&TrialRecord::mode, engine::therapy_mode_from_string>("mode"),
    named<&TrialRecord::outcome, engine::trial_outcome_from_string>("outcome"),
    integer<&TrialRecord::selected_target>("selected_target"),
    integer<&TrialRecord::intended_target>("intended_target"),
    flag<&TrialRecord::robot_initiated>("robot_initiated"),
    real<&TrialRecord::initiation_s>("initiation_s"),
    integer<&TrialRecord::stalls>("stalls"),
    real<&TrialRecord::assist_impulse_ns>("assist_impulse_ns"),
    optional_real<&TrialRecord::assistance>("assistance"),
    named<&TrialRecord::assistance_change, engine::assistance_change_from_string>(
        "assistance_change"),
    TrialColumn{"metrics_json",
                [](Statement& s, int i, const TrialRow& r) { s.bind_text(i, r.metrics_json); },
                [](const Statement& s, int i, TrialRow& r) {
                  r.metrics_json = s.column_text(i);
                  return true;
                }},
    TrialColumn{"analysis_version",
                [](Statement& s, int i, const TrialRow& r) { s.bind_int64(i, r.analysis_version); },
                [](const Statement& s, int i, TrialRow& r) {
                  r.analysis_version = static_cast<int>(s.column_int64(i));
                  return true;
                }},
};

std::string column_names() {
  std::string names;
  for (const auto& c : kColumns) {
    if (!names.empty()) names += ", ";
    names += c.name;
  }
  return names;
}

}  // namespace

const std::string& trial_insert_sql() {
  static const std::string sql = [] {
    std::string values;
    for (std::size_t i = 1; i <= kColumns.size(); ++i)
      values += (i > 1 ? ", ?" : "?") + std::to_string(i);
    return "INSERT INTO trials (" + column_names() + ") VALUES (" + values + ")";
  }();
  return sql;
}

const std::string& trial_select_sql() {
  static const std::string sql = "SELECT " + column_names() + " FROM trials ";
  return sql;
}

void bind_trial(Statement& insert, const TrialRow& row) {
  for (std::size_t i = 0; i < kColumns.size(); ++i)
    kColumns[i].bind(insert, static_cast<int>(i) + 1, row);
}

engine::Result<TrialRow> read_trial(const Statement& select) {
  TrialRow row;
  for (std::size_t i = 0; i < kColumns.size(); ++i) {
    if (!kColumns[i].read(select, static_cast<int>(i), row)) {
      return engine::Error{engine::ErrorCode::db_corrupt,
                           "trial " + std::to_string(row.trial.index) + " has an unknown " +
                               std::string(kColumns[i].name) + " '" +
                               select.column_text(static_cast<int>(i)) + "'",
                           ""};
    }
  }
  return row;
}

}  // namespace bead::db
