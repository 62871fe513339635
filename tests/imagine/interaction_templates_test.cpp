// Template mode's interaction library: the prompt-to-template mapping, its reasons and fallback, and the library's
// consistency with the pose library.
#include "genzi/imagine/interaction_templates.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>

#include "genzi/core/error.h"
#include "genzi/lift/synthetic_poses.h"

namespace genzi::imagine {
namespace {

struct Expected {
  const char* prompt;
  const char* template_name;
};

// The documented mapping: verbs in several forms, nouns choosing among the templates sharing a verb.
const Expected kMapping[] = {
    {"a person standing in the room", "stand"},
    {"Someone stands by the window.", "stand"},
    {"he stood there", "stand"},
    {"sit in the armchair", "sit_chair"},
    {"a man sitting on a chair", "sit_chair"},
    {"sitting", "sit_chair"},
    {"A woman is seated at the desk", "sit_chair"},
    {"sitting on a bench", "sit_bench"},
    {"she sat on the bench", "sit_bench"},
    {"someone sits on the couch", "sit_sofa"},
    {"relaxing on the sofa", "sit_sofa"},
    {"perched on a bar stool", "sit_stool"},
    {"sitting on the edge of the bed", "sit_bed"},
    {"sitting cross-legged on the floor", "sit_floor"},
    {"a child sits on the rug", "sit_floor"},
    {"lying on the double bed", "lie_back"},
    {"a person lies on the mattress", "lie_back"},
    {"sleeping on his back", "lie_back"},
    {"resting on the bed", "lie_back"},
    {"lying on her side on the bed", "lie_side"},
    {"lay sideways", "lie_side"},
    {"lying on the floor", "lie_floor"},
    {"lying on the sofa", "lie_sofa"},
    {"a man laying on the bench", "lie_sofa"},
    {"lying in the bathtub", "lie_bathtub"},
    {"sitting in the tub", "lie_bathtub"},
    {"soaking in a bath", "lie_bathtub"},
    {"leaning on the kitchen counter", "lean_counter"},
    {"leans on the table", "lean_counter"},
    {"leaning on the railing", "lean_rail"},
    {"leant against the wall", "lean_rail"},
    {"crouching on the floor", "crouch"},
    {"squatting", "crouch"},
    {"kneeling on the carpet", "kneel"},
    {"she knelt", "kneel"},
    {"reaching up to the top shelf", "reach_up"},
    {"reaches for the cabinet", "reach_up"},
    {"walking through the room", "walk"},
    {"a woman strolls across the hallway", "walk"},
    {"climb the stairs", "climb_stairs"},
    {"going up the staircase", "climb_stairs"},
    {"walking up the steps", "climb_stairs"},
    {"standing on the stairs", "climb_stairs"},
    {"ascending", "climb_stairs"},
    {"stepping up onto the platform", "step_up"},
};

TEST(InteractionTemplates, PromptsMapToTheDocumentedTemplates) {
  for (const Expected& e : kMapping) {
    SCOPED_TRACE(e.prompt);
    const TemplateChoice choice = choose_template(e.prompt);
    ASSERT_NE(choice.chosen, nullptr);
    EXPECT_EQ(choice.chosen->name, e.template_name) << choice.reason;
    EXPECT_FALSE(choice.fallback);
  }
}

TEST(InteractionTemplates, ReasonNamesTheMatchedWordsAndTheTemplate) {
  const TemplateChoice bench = choose_template("Sitting on a bench.");
  EXPECT_NE(bench.reason.find("'sitting'"), std::string::npos) << bench.reason;
  EXPECT_NE(bench.reason.find("'bench'"), std::string::npos) << bench.reason;
  EXPECT_NE(bench.reason.find("sit_bench"), std::string::npos) << bench.reason;

  const TemplateChoice stairs = choose_template("he is going up the stairs");
  EXPECT_NE(stairs.reason.find("'going up'"), std::string::npos) << stairs.reason;
  EXPECT_NE(stairs.reason.find("'stairs'"), std::string::npos) << stairs.reason;

  const TemplateChoice side = choose_template("lying on her side on the bed");
  EXPECT_NE(side.reason.find("'side'"), std::string::npos) << side.reason;
  EXPECT_NE(side.reason.find("'bed'"), std::string::npos) << side.reason;

  // A verb alone: the first template with it, and the reason says no noun decided.
  const TemplateChoice plain = choose_template("squatting");
  EXPECT_NE(plain.reason.find("'squatting'"), std::string::npos) << plain.reason;
  EXPECT_NE(plain.reason.find("no noun"), std::string::npos) << plain.reason;
}

TEST(InteractionTemplates, EqualCandidatesAreListedAsAlternativesInLibraryOrder) {
  // "lying on the bed": lie_back and lie_side both match 'lying' and 'bed'; lie_back comes first.
  const TemplateChoice bed = choose_template("lying on the bed");
  EXPECT_EQ(bed.chosen->name, "lie_back");
  EXPECT_NE(std::find(bed.alternatives.begin(), bed.alternatives.end(), "lie_side"), bed.alternatives.end());
  // Plain "sitting" ties every sitting template at no noun.
  const TemplateChoice sit = choose_template("sitting");
  ASSERT_GE(sit.alternatives.size(), 3u);
  EXPECT_EQ(sit.alternatives[0], "sit_sofa");
  EXPECT_EQ(sit.alternatives[1], "sit_bench");
  // A decisive noun leaves no alternatives.
  EXPECT_TRUE(choose_template("climb the stairs").alternatives.empty());
}

TEST(InteractionTemplates, NoVerbFallsBackToStandingAndNeverThrows) {
  for (const char* prompt : {"juggling", "a person juggling three balls", "", "   ", "!!!", "the bed",
                             "\xff\xfe\x80 caf\xc3\xa9", "standup comedy"}) {
    SCOPED_TRACE(prompt);
    TemplateChoice choice;
    EXPECT_NO_THROW(choice = choose_template(prompt));
    ASSERT_NE(choice.chosen, nullptr);
    EXPECT_EQ(choice.chosen->name, "stand");
    EXPECT_TRUE(choice.fallback);
    EXPECT_NE(choice.reason.find("fallback"), std::string::npos);
    EXPECT_TRUE(choice.alternatives.empty());
  }
  EXPECT_FALSE(choose_template("standing").fallback);  // stand chosen by its verb is no fallback
}

TEST(InteractionTemplates, WordsAreWholeLowerCaseLetterRuns) {
  EXPECT_EQ(prompt_words("Sitting, cross-legged ON the\tfloor!2x"),
            (std::vector<std::string>{"sitting", "cross", "legged", "on", "the", "floor", "x"}));
  EXPECT_TRUE(prompt_words(" 123 ").empty());
  // Whole words only: "understand" holds "stand" but is not the verb.
  EXPECT_TRUE(choose_template("I understand").fallback);
  // A phrase verb needs its words in a row ("gone" alone is no verb).
  EXPECT_EQ(choose_template("gone up the stairs").chosen->name, "climb_stairs");
  EXPECT_TRUE(choose_template("up, gone").fallback);
}

TEST(InteractionTemplates, LibraryIsConsistentWithThePoseLibrary) {
  std::set<std::string_view> names;
  for (const InteractionTemplate& t : interaction_templates()) {
    SCOPED_TRACE(std::string(t.name));
    EXPECT_TRUE(names.insert(t.name).second) << "duplicate name";
    EXPECT_FALSE(t.description.empty());
    EXPECT_NO_THROW(lift::synthetic_pose(t.pose));
    EXPECT_NO_THROW(lift::synthetic_pose(t.decoy_pose));
    EXPECT_NE(t.decoy_pose, t.pose);
    EXPECT_FALSE(t.verbs.empty());
    for (std::string_view word : t.verbs) {
      // Matchable: lower-case letter runs separated by single spaces, as prompt_words splits a prompt.
      std::string rejoined;
      for (const std::string& part : prompt_words(word)) rejoined += (rejoined.empty() ? "" : " ") + part;
      EXPECT_EQ(rejoined, word) << "verb '" << word << "'";
    }
    for (std::string_view word : t.nouns) {
      EXPECT_EQ(prompt_words(word), std::vector<std::string>{std::string(word)}) << "noun '" << word << "'";
    }
    EXPECT_EQ(&interaction_template(t.name), &t);
  }
  EXPECT_THROW(interaction_template("juggle"), Error);
  try {
    interaction_template("juggle");
  } catch (const Error& e) {
    EXPECT_EQ(e.context().field, "template");
    EXPECT_NE(e.context().expected.find("sit_bench"), std::string::npos);
  }
}

TEST(InteractionTemplates, CoversEveryKindTheIssueLists) {
  // Issue: stand, sit (chair, bench, stool, floor), lie (back, side), lean (rail or counter), crouch, kneel,
  // reach up, walk, climb stairs, and bathtub or bed variants. Each needs its own body pose where the body differs.
  const std::pair<const char*, const char*> kinds[] = {
      {"stand", "stand"},         {"sit_chair", "sit"},        {"sit_bench", "sit"},     {"sit_stool", "sit"},
      {"sit_floor", "sit_floor"}, {"lie_back", "lie_back"},    {"lie_side", "lie_side"}, {"lean_rail", "lean"},
      {"lean_counter", "lean"},   {"crouch", "crouch"},        {"kneel", "kneel"},       {"reach_up", "reach_up"},
      {"walk", "walk"},           {"climb_stairs", "stand_stairs"}, {"lie_bathtub", "recline"},
  };
  for (const auto& [name, pose] : kinds) {
    SCOPED_TRACE(name);
    EXPECT_EQ(interaction_template(name).pose, pose);
  }
  EXPECT_EQ(interaction_template("sit_chair").support, SupportSurface::seat);
  EXPECT_EQ(interaction_template("lie_back").support, SupportSurface::bed);
  EXPECT_EQ(interaction_template("sit_floor").support, SupportSurface::floor);
  EXPECT_EQ(interaction_template("climb_stairs").support, SupportSurface::step);
  EXPECT_EQ(interaction_templates().front().name, "stand");  // the fallback is in the library
}

TEST(InteractionTemplates, SupportSurfacesHaveNames) {
  EXPECT_EQ(support_surface_name(SupportSurface::seat), "seat");
  EXPECT_EQ(support_surface_name(SupportSurface::bed), "bed");
  EXPECT_EQ(support_surface_name(SupportSurface::floor), "floor");
  EXPECT_EQ(support_surface_name(SupportSurface::step), "step");
}

}  // namespace
}  // namespace genzi::imagine
