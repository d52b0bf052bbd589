#include <gtest/gtest.h>

#include <algorithm>

#include "db/store.hpp"
#include "tests/unit/db/test_support.hpp"

namespace bead::db {
namespace {

using testing::TempDir;

class ExercisePresetsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto opened = Store::open(dir_.file("bead.db"));
    ASSERT_TRUE(opened.ok()) << opened.error().message;
    store_.emplace(std::move(opened.value()));
    ASSERT_TRUE(store_->database()
                    .connection()
                    .exec("INSERT INTO users (id, username, role, password_hash) VALUES "
                          "(4, 'ann', 'therapist', '$argon2id$x'), "
                          "(5, 'bob', 'therapist', '$argon2id$y')")
                    .ok());
  }

  static NewExercisePreset preset(std::string key, std::string name, std::string goal,
                                  std::optional<std::int64_t> by) {
    NewExercisePreset p;
    p.key = std::move(key);
    p.name = std::move(name);
    p.goal = std::move(goal);
    p.purpose = "why: " + p.name;
    p.exercise_json = R"({"kind":"point_to_point","targets":[[0.1,0,0]]})";
    p.created_by = by;
    return p;
  }

  static NewExercisePreset shipped(std::string key, std::string name, std::string goal) {
    NewExercisePreset p = preset(std::move(key), std::move(name), std::move(goal), std::nullopt);
    p.shipped = true;
    return p;
  }

  static std::vector<std::string> keys(const std::vector<ExercisePresetRecord>& list) {
    std::vector<std::string> out;
    for (const auto& p : list) out.push_back(p.key + "@" + std::to_string(p.version));
    return out;
  }

  TempDir dir_;
  std::optional<Store> store_;
};

TEST_F(ExercisePresetsTest, EachSaveOfAKeyIsItsNextVersion) {
  auto v1 = store_->add_exercise_preset(preset("user4:reach", "Reach", "reach", 4));
  ASSERT_TRUE(v1.ok()) << v1.error().message;
  EXPECT_EQ(v1->version, 1);
  EXPECT_EQ(v1->key, "user4:reach");
  EXPECT_EQ(v1->name, "Reach");
  EXPECT_EQ(v1->goal, "reach");
  EXPECT_EQ(v1->purpose, "why: Reach");
  EXPECT_EQ(v1->exercise_json, R"({"kind":"point_to_point","targets":[[0.1,0,0]]})");
  EXPECT_FALSE(v1->shipped);
  EXPECT_EQ(v1->created_by, std::optional<std::int64_t>(4));
  EXPECT_EQ(v1->created_by_username, std::optional<std::string>("ann"));
  ASSERT_FALSE(v1->created_at.empty());
  EXPECT_EQ(v1->created_at.back(), 'Z');

  NewExercisePreset changed = preset("user4:reach", "Reach", "reach", 4);
  changed.exercise_json = R"({"kind":"point_to_point","targets":[[0.12,0,0]]})";
  auto v2 = store_->add_exercise_preset(changed);
  ASSERT_TRUE(v2.ok()) << v2.error().message;
  EXPECT_EQ(v2->version, 2);
  EXPECT_NE(v2->id, v1->id);
  auto v3 = store_->add_exercise_preset(changed);
  ASSERT_TRUE(v3.ok()) << v3.error().message;
  EXPECT_EQ(v3->version, 3);
  // Another key starts at 1.
  auto other = store_->add_exercise_preset(preset("user4:lift", "Lift", "lift", 4));
  ASSERT_TRUE(other.ok()) << other.error().message;
  EXPECT_EQ(other->version, 1);

  // Every version is kept.
  auto old = store_->get_exercise_preset(v1->id);
  ASSERT_TRUE(old.ok()) << old.error().message;
  EXPECT_EQ(old->version, 1);
  EXPECT_EQ(old->exercise_json, v1->exercise_json);
  auto newer = store_->get_exercise_preset(v2->id);
  ASSERT_TRUE(newer.ok());
  EXPECT_EQ(newer->exercise_json, changed.exercise_json);
}

TEST_F(ExercisePresetsTest, AShippedVersionIsStoredOnce) {
  auto first = store_->add_shipped_exercise_preset(shipped("reach-forward", "Forward", "reach"), 1);
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_TRUE(*first);
  NewExercisePreset renamed = shipped("reach-forward", "Forward (renamed)", "reach");
  auto again = store_->add_shipped_exercise_preset(renamed, 1);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_FALSE(*again);
  auto list = store_->list_exercise_presets(std::nullopt);
  ASSERT_TRUE(list.ok()) << list.error().message;
  ASSERT_EQ(list->size(), 1u);
  EXPECT_EQ((*list)[0].name, "Forward");  // the stored version unchanged
  EXPECT_TRUE((*list)[0].shipped);
  EXPECT_EQ((*list)[0].version, 1);
  EXPECT_EQ((*list)[0].created_by, std::nullopt);
  EXPECT_EQ((*list)[0].created_by_username, std::nullopt);

  // A new shipped version is stored, and is the one listed.
  auto v2 = store_->add_shipped_exercise_preset(renamed, 2);
  ASSERT_TRUE(v2.ok()) << v2.error().message;
  EXPECT_TRUE(*v2);
  list = store_->list_exercise_presets(std::nullopt);
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 1u);
  EXPECT_EQ((*list)[0].version, 2);
  EXPECT_EQ((*list)[0].name, "Forward (renamed)");
  // Loading the same versions again (the next start) adds nothing.
  EXPECT_FALSE(*store_->add_shipped_exercise_preset(shipped("reach-forward", "x", "reach"), 1));
  EXPECT_FALSE(*store_->add_shipped_exercise_preset(renamed, 2));
  EXPECT_EQ(store_->list_exercise_presets(std::nullopt)->size(), 1u);
}

TEST_F(ExercisePresetsTest, TheListHasTheNewestVersionOfEachKeyShippedAndTheTherapistsOwn) {
  ASSERT_TRUE(*store_->add_shipped_exercise_preset(shipped("s-lift", "Lift", "lift"), 1));
  ASSERT_TRUE(*store_->add_shipped_exercise_preset(shipped("s-reach", "Reach", "reach"), 1));
  ASSERT_TRUE(*store_->add_shipped_exercise_preset(shipped("s-reach", "Reach", "reach"), 2));
  ASSERT_TRUE(store_->add_exercise_preset(preset("user4:mine", "Mine", "reach", 4)).ok());
  ASSERT_TRUE(store_->add_exercise_preset(preset("user4:mine", "Mine", "reach", 4)).ok());
  ASSERT_TRUE(store_->add_exercise_preset(preset("user5:bobs", "Bob's", "lift", 5)).ok());

  auto ann = store_->list_exercise_presets(4);
  ASSERT_TRUE(ann.ok()) << ann.error().message;
  // Shipped first, then by goal and name.
  EXPECT_EQ(keys(*ann), (std::vector<std::string>{"s-lift@1", "s-reach@2", "user4:mine@2"}));

  auto bob = store_->list_exercise_presets(5);
  ASSERT_TRUE(bob.ok()) << bob.error().message;
  EXPECT_EQ(keys(*bob), (std::vector<std::string>{"s-lift@1", "s-reach@2", "user5:bobs@1"}));

  // Someone who made none sees the shipped ones.
  EXPECT_EQ(keys(*store_->list_exercise_presets(77)),
            (std::vector<std::string>{"s-lift@1", "s-reach@2"}));

  // None given: every one.
  auto all = store_->list_exercise_presets(std::nullopt);
  ASSERT_TRUE(all.ok()) << all.error().message;
  EXPECT_EQ(keys(*all),
            (std::vector<std::string>{"s-lift@1", "s-reach@2", "user5:bobs@1", "user4:mine@2"}));
  for (const auto& p : *all) {
    if (p.key == "user5:bobs") {
      EXPECT_EQ(p.created_by_username, std::optional<std::string>("bob"));
    }
  }
}

TEST_F(ExercisePresetsTest, AnUnknownPresetIsNotFound) {
  auto missing = store_->get_exercise_preset(12345);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, "not_found");
  EXPECT_EQ(missing.error().field, "id");
  EXPECT_NE(missing.error().message.find("12345"), std::string::npos) << missing.error().message;
  auto empty = store_->list_exercise_presets(std::nullopt);
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->empty());
}

TEST_F(ExercisePresetsTest, PresetsSurviveReopening) {
  auto saved = store_->add_exercise_preset(preset("user4:reach", "Reach", "reach", 4));
  ASSERT_TRUE(saved.ok());
  store_.reset();
  auto reopened = Store::open(dir_.file("bead.db"));
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  auto got = reopened->get_exercise_preset(saved->id);
  ASSERT_TRUE(got.ok()) << got.error().message;
  EXPECT_EQ(got->key, "user4:reach");
  auto next = reopened->add_exercise_preset(preset("user4:reach", "Reach", "reach", 4));
  ASSERT_TRUE(next.ok()) << next.error().message;
  EXPECT_EQ(next->version, 2);
}

}  // namespace
}  // namespace bead::db
