#include "server/json/patient_input.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

using nlohmann::json;

engine::Error create_error(const char* text) {
  auto r = new_patient_from_json(json::parse(text));
  EXPECT_FALSE(r.ok()) << text;
  return r.ok() ? engine::Error{} : r.error();
}

engine::Error update_error(const char* text) {
  auto r = patient_update_from_json(json::parse(text));
  EXPECT_FALSE(r.ok()) << text;
  return r.ok() ? engine::Error{} : r.error();
}

RouteParams query(std::map<std::string, std::string, std::less<>> q) {
  RouteParams params;
  params.query = std::move(q);
  return params;
}

TEST(PatientInput, ANewPatientHasDefaultsAndATrimmedName) {
  auto p = new_patient_from_json(json::parse(R"({"display_name": "  P-014 "})"));
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->display_name, "P-014");
  EXPECT_FALSE(p->birth_year.has_value());
  EXPECT_EQ(p->affected_side, "unknown");
  EXPECT_EQ(p->notes, "");
  p = new_patient_from_json(json::parse(
      R"({"display_name": "P", "birth_year": 1958, "affected_side": "left", "notes": "n"})"));
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->birth_year, 1958);
  EXPECT_EQ(p->affected_side, "left");
  EXPECT_EQ(p->notes, "n");
}

TEST(PatientInput, ANewPatientsErrorsNameTheField) {
  EXPECT_EQ(create_error(R"({})").field, "display_name");
  EXPECT_EQ(create_error(R"({"display_name": "  "})").field, "display_name");
  EXPECT_EQ(create_error(R"({"display_name": "P", "birth_year": 1899})").field, "birth_year");
  EXPECT_EQ(create_error(R"({"display_name": "P", "affected_side": "up"})").field, "affected_side");
  const auto unknown = create_error(R"({"display_name": "P", "ward": 3})");
  EXPECT_EQ(unknown.field, "ward");
  EXPECT_EQ(unknown.code, "unknown_field");
  const std::string long_notes =
      R"({"display_name": "P", "notes": ")" + std::string(2001, 'x') + R"("})";
  EXPECT_EQ(create_error(long_notes.c_str()).field, "notes");
}

TEST(PatientInput, AnUpdateHasOnlyTheGivenFields) {
  auto u = patient_update_from_json(json::parse(R"({"notes": "follow-up"})"));
  ASSERT_TRUE(u.ok()) << u.error().message;
  EXPECT_EQ(u->notes, "follow-up");
  EXPECT_FALSE(u->display_name || u->birth_year || u->affected_side);

  u = patient_update_from_json(
      json::parse(R"({"display_name": " P-2 ", "birth_year": 1960, "affected_side": "both"})"));
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->display_name, "P-2");
  ASSERT_TRUE(u->birth_year.has_value());
  EXPECT_EQ(*u->birth_year, 1960);
  EXPECT_EQ(u->affected_side, "both");
  EXPECT_FALSE(u->notes.has_value());

  // null clears the birth year.
  u = patient_update_from_json(json::parse(R"({"birth_year": null})"));
  ASSERT_TRUE(u.ok());
  ASSERT_TRUE(u->birth_year.has_value());
  EXPECT_FALSE(u->birth_year->has_value());
  EXPECT_FALSE(u->empty());
}

TEST(PatientInput, AnUpdateIsCheckedAsANewPatientIs) {
  const auto empty = update_error(R"({})");
  EXPECT_EQ(empty.code, "missing_field");
  EXPECT_NE(empty.message.find("display_name"), std::string::npos);
  const auto unknown = update_error(R"({"notes": "x", "owner_id": 2})");
  EXPECT_EQ(unknown.code, "unknown_field");
  EXPECT_EQ(unknown.field, "owner_id");
  EXPECT_EQ(update_error(R"({"display_name": ""})").field, "display_name");
  EXPECT_EQ(update_error(R"({"display_name": null})").field, "display_name");
  EXPECT_EQ(update_error(R"({"notes": null})").field, "notes");
  EXPECT_EQ(update_error(R"({"birth_year": 3000})").field, "birth_year");
  EXPECT_EQ(update_error(R"({"birth_year": "1958"})").field, "birth_year");
  EXPECT_EQ(update_error(R"({"affected_side": "up"})").field, "affected_side");
  EXPECT_EQ(update_error(R"({"notes": 5})").field, "notes");
  const std::string long_name = R"({"display_name": ")" + std::string(101, 'x') + R"("})";
  EXPECT_EQ(update_error(long_name.c_str()).field, "display_name");
}

TEST(PatientInput, TheClinicalRecordsFieldsAreCheckedAndOnsetCanBeCleared) {
  auto p = new_patient_from_json(json::parse(
      R"({"display_name": "P", "diagnosis": "Haemorrhagic stroke", "onset_date": "2026-03-14",
          "dominant_hand": "left"})"));
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->diagnosis, "Haemorrhagic stroke");
  EXPECT_EQ(p->onset_date, std::optional<std::string>("2026-03-14"));
  EXPECT_EQ(p->dominant_hand, "left");
  auto defaults = new_patient_from_json(json::parse(R"({"display_name": "P"})"));
  EXPECT_EQ(defaults->dominant_hand, "unknown");
  EXPECT_EQ(defaults->onset_date, std::nullopt);

  const auto bad_date = create_error(R"({"display_name": "P", "onset_date": "14/03/2026"})");
  EXPECT_EQ(bad_date.field, "onset_date");
  EXPECT_NE(bad_date.message.find("YYYY-MM-DD"), std::string::npos) << bad_date.message;
  EXPECT_EQ(create_error(R"({"display_name": "P", "onset_date": "2999-01-01"})").field,
            "onset_date");
  EXPECT_EQ(create_error(R"({"display_name": "P", "dominant_hand": "both"})").field,
            "dominant_hand");
  const std::string long_diagnosis =
      R"({"display_name": "P", "diagnosis": ")" + std::string(201, 'x') + R"("})";
  EXPECT_EQ(create_error(long_diagnosis.c_str()).field, "diagnosis");

  auto u = patient_update_from_json(json::parse(R"({"onset_date": null})"));
  ASSERT_TRUE(u.ok()) << u.error().message;
  ASSERT_TRUE(u->onset_date.has_value());
  EXPECT_FALSE(u->onset_date->has_value());
  EXPECT_EQ(update_error(R"({"diagnosis": null})").field, "diagnosis");
}

TEST(PatientInput, TheListQueryHidesDisabledPatientsByDefault) {
  auto f = patient_filter_from_query(query({}));
  ASSERT_TRUE(f.ok());
  EXPECT_FALSE(f->include_disabled);
  EXPECT_EQ(f->text, "");
  EXPECT_FALSE(f->owner_id.has_value());
  f = patient_filter_from_query(query({{"q", "50% jan_"}, {"include_disabled", "true"}}));
  ASSERT_TRUE(f.ok());
  EXPECT_TRUE(f->include_disabled);
  EXPECT_EQ(f->text, "50% jan_");
  EXPECT_FALSE(patient_filter_from_query(query({{"include_disabled", "false"}}))->include_disabled);
  // 100 characters, not bytes.
  std::string hundred;
  for (int i = 0; i < 100; ++i) hundred += "\xC3\xA9";
  EXPECT_TRUE(patient_filter_from_query(query({{"q", hundred}})).ok());
}

TEST(PatientInput, BadListQueriesNameTheParameter) {
  auto f = patient_filter_from_query(query({{"q", std::string(101, 'x')}}));
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().field, "q");
  EXPECT_EQ(f.error().code, "invalid_field");
  for (const char* bad : {"yes", "1", "", "TRUE"}) {
    f = patient_filter_from_query(query({{"include_disabled", bad}}));
    ASSERT_FALSE(f.ok()) << bad;
    EXPECT_EQ(f.error().field, "include_disabled");
  }
}

}  // namespace
}  // namespace bead::server
