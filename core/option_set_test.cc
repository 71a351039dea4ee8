#include "core/option_set.h"

#include <string>

#include <gtest/gtest.h>

namespace ento3d {
namespace {

enum class Shape { kRound, kFlat };

struct InnerOptions {
  int degree = 4;
  Shape shape = Shape::kFlat;
};

struct OuterOptions {
  double distance = 8.0;
  bool overlays = true;
  std::string name = "fly";
  InnerOptions inner;
};

void DescribeOptions(OptionSet<InnerOptions>* set) {
  set->Add("degree", &InnerOptions::degree, "Degree").Range(0, 6);
  set->AddChoice("shape", &InnerOptions::shape, {"round", "flat"}, "Shape");
}

void DescribeOptions(OptionSet<OuterOptions>* set) {
  set->Add("distance", &OuterOptions::distance, "Distance").Above(0);
  set->Add("overlays", &OuterOptions::overlays, "Overlays");
  set->Add("name", &OuterOptions::name, "Name");
  set->Include("inner", &OuterOptions::inner);
}

TEST(OptionSet, NestedFieldsGetThePrefixAndReachTheNestedStruct) {
  const OptionSet<OuterOptions> set = DeclaredOptions<OuterOptions>("outer");
  ASSERT_EQ(set.fields().size(), 5u);
  EXPECT_EQ(set.fields()[3].name, "inner-degree");
  EXPECT_EQ(set.fields()[3].group, "inner");
  EXPECT_EQ(set.fields()[0].group, "outer");
  OuterOptions options;
  *static_cast<int*>(set.fields()[3].locate(&options)) = 2;
  EXPECT_EQ(options.inner.degree, 2);
  EXPECT_EQ(set.fields()[3].ValueText(&options), "2");
}

TEST(OptionSet, ValuesAreWrittenAsText) {
  const OptionSet<OuterOptions> set = DeclaredOptions<OuterOptions>();
  OuterOptions options;
  options.distance = 0.55;
  EXPECT_EQ(set.fields()[0].ValueText(&options), "0.55");
  EXPECT_EQ(set.fields()[1].ValueText(&options), "true");
  EXPECT_EQ(set.fields()[2].ValueText(&options), "fly");
  EXPECT_EQ(set.fields()[4].ValueText(&options), "flat");
}

TEST(OptionSet, ChoicesAreSetByName) {
  const OptionSet<OuterOptions> set = DeclaredOptions<OuterOptions>();
  OuterOptions options;
  const OptionField& shape = set.fields()[4];
  EXPECT_EQ(shape.type, OptionField::Type::kChoice);
  EXPECT_TRUE(shape.choice_set(&options, "round"));
  EXPECT_EQ(options.inner.shape, Shape::kRound);
  EXPECT_FALSE(shape.choice_set(&options, "square"));
  EXPECT_EQ(options.inner.shape, Shape::kRound);
}

TEST(OptionSet, RangesAreCheckedAndNamed) {
  OuterOptions options;
  std::string error;
  EXPECT_TRUE(CheckDeclaredRanges(options, &error));
  options.inner.degree = 7;
  EXPECT_FALSE(CheckDeclaredRanges(options, &error));
  EXPECT_EQ(error, "inner-degree = 7: must be 0 to 6");
  options.inner.degree = 6;
  options.distance = 0;
  EXPECT_FALSE(CheckDeclaredRanges(options, &error));
  EXPECT_EQ(error, "distance = 0: must be > 0");
  options.distance = std::nan("");
  EXPECT_FALSE(CheckDeclaredRanges(options, &error));
  EXPECT_NE(error.find("distance = nan"), std::string::npos);
}

struct FloatOptions {
  float norm = 0.25f;
  size_t count = 3;
};

void DescribeOptions(OptionSet<FloatOptions>* set) {
  set->Add("norm", &FloatOptions::norm, "Norm").AtLeast(0);
  set->Add("count", &FloatOptions::count, "Count").AtMost(10);
}

TEST(OptionSet, FloatAndSizeFieldsAreTextAndRanges) {
  const OptionSet<FloatOptions> set = DeclaredOptions<FloatOptions>();
  FloatOptions options;
  EXPECT_EQ(set.fields()[0].type, OptionField::Type::kFloat);
  EXPECT_EQ(set.fields()[0].ValueText(&options), "0.25");
  EXPECT_EQ(set.fields()[1].ValueText(&options), "3");
  std::string error;
  options.count = 11;
  EXPECT_FALSE(CheckDeclaredRanges(options, &error));
  EXPECT_EQ(error, "count = 11: must be <= 10");
  options.count = 1;
  options.norm = -1;
  EXPECT_FALSE(CheckDeclaredRanges(options, &error));
}

TEST(OptionSet, RangeTextSaysTheBounds) {
  OptionField field;
  EXPECT_EQ(field.RangeText(), "");
  EXPECT_EQ(field.AtLeast(0).Below(1).RangeText(), ">= 0 and < 1");
  OptionField closed;
  EXPECT_EQ(closed.Range(1, 10).RangeText(), "1 to 10");
}

}  // namespace
}  // namespace ento3d
