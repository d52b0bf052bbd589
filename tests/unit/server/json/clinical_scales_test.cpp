#include "server/json/clinical_scales.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

using nlohmann::json;

engine::Error refused(const json& body) {
  auto score = clinical_score_from_json(body);
  EXPECT_FALSE(score.ok()) << body.dump();
  return score.ok() ? engine::Error{} : score.error();
}

TEST(ClinicalScales, AWholeNumberScoreInItsScalesRange) {
  auto fm =
      clinical_score_from_json({{"scale", "fm_ue"}, {"assessed_on", "2026-11-02"}, {"score", 34}});
  ASSERT_TRUE(fm.ok()) << fm.error().message;
  EXPECT_EQ(fm->scale, "fm_ue");
  EXPECT_EQ(fm->score, 34);
  EXPECT_EQ(fm->part, std::nullopt);

  const auto high = refused({{"scale", "fm_ue"}, {"assessed_on", "2026-11-02"}, {"score", 67}});
  EXPECT_EQ(high.field, "score");
  EXPECT_NE(high.message.find("66"), std::string::npos) << high.message;
  EXPECT_EQ(refused({{"scale", "arat"}, {"assessed_on", "2026-11-02"}, {"score", 20.5}}).field,
            "score");
  EXPECT_EQ(refused({{"scale", "barthel"}, {"assessed_on", "2026-11-02"}, {"score", 20}}).field,
            "scale");
}

TEST(ClinicalScales, AshworthGradesByMuscleGroup) {
  auto mas = clinical_score_from_json({{"scale", "mas"},
                                       {"assessed_on", "2026-11-02"},
                                       {"part", "elbow_flexors"},
                                       {"grade", "1+"}});
  ASSERT_TRUE(mas.ok()) << mas.error().message;
  EXPECT_EQ(mas->score, 1.5);
  EXPECT_EQ(mas->part, std::optional<std::string>("elbow_flexors"));

  db::ClinicalScoreRecord stored;
  stored.scale = "mas";
  stored.score = 1.5;
  stored.part = "elbow_flexors";
  EXPECT_EQ(clinical_score_json(stored)["grade"], "1+");

  const auto no_part = refused({{"scale", "mas"}, {"assessed_on", "2026-11-02"}, {"grade", "2"}});
  EXPECT_EQ(no_part.field, "part");
  EXPECT_EQ(no_part.code, "missing_field");
  EXPECT_EQ(refused({{"scale", "mas"},
                     {"assessed_on", "2026-11-02"},
                     {"part", "elbow_flexors"},
                     {"grade", "5"}})
                .field,
            "grade");
  EXPECT_EQ(refused({{"scale", "mas"},
                     {"assessed_on", "2026-11-02"},
                     {"part", "elbow_flexors"},
                     {"score", 2}})
                .field,
            "score");
  EXPECT_EQ(refused({{"scale", "fm_ue"},
                     {"assessed_on", "2026-11-02"},
                     {"part", "elbow_flexors"},
                     {"score", 2}})
                .field,
            "part");
}

TEST(ClinicalScales, TheDateIsARealDayNotInTheFuture) {
  for (const char* bad :
       {"2026-02-30", "14/03/2026", "2026-3-14", "", "3026-01-01", "1899-12-31"}) {
    const auto e = refused({{"scale", "arat"}, {"assessed_on", bad}, {"score", 20}});
    EXPECT_EQ(e.field, "assessed_on") << bad;
  }
  EXPECT_EQ(refused({{"scale", "arat"}, {"score", 20}}).code, "missing_field");
  EXPECT_TRUE(
      clinical_score_from_json({{"scale", "arat"}, {"assessed_on", "2024-02-29"}, {"score", 20}})
          .ok());
}

TEST(ClinicalScales, TheListSaysEachScalesRangeGradesAndParts) {
  const json scales = clinical_scales_json();
  ASSERT_EQ(scales.size(), clinical_scales().size());
  for (const json& s : scales) {
    EXPECT_FALSE(s["label"].get<std::string>().empty());
    EXPECT_LT(s["minimum"].get<double>(), s["maximum"].get<double>());
  }
  const ClinicalScale* mas = find_clinical_scale("mas");
  ASSERT_NE(mas, nullptr);
  EXPECT_EQ(mas->grades.size(), 6u);
  EXPECT_EQ(find_clinical_scale("fm_ue")->max, 66);
  EXPECT_EQ(find_clinical_scale("arat")->max, 57);
  EXPECT_EQ(find_clinical_scale("nope"), nullptr);
}

}  // namespace
}  // namespace bead::server
