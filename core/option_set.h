// One declaration per option. An options struct lists its fields once, in a
// free function beside the struct:
//
//   void DescribeOptions(OptionSet<MaskOptions>* set) {
//     set->Add("seed-distance", &MaskOptions::seed_distance,
//              "Colour distance (noise sigmas) that seeds the specimen")
//         .Above(0);
//     set->Include("background", &MaskOptions::background);
//   }
//
// From that list the cli makes each subcommand's flags (cli/option_flags.h),
// so the rig.yaml `pipeline:` keys, `ento3d config --dump`, the steps'
// stamps and the bench flags follow; Check() enforces the declared ranges
// through CheckDeclaredRanges() and adds what relates several fields. The
// default is the struct's member initialiser, read from a default-built
// struct. Field types: bool, int, size_t, float, double, std::string, or an
// enum declared with its names (AddChoice).
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace ento3d {

// One declared field, with its type erased: the accessors take the root
// struct (the one the set was made for) as void*.
struct OptionField {
  enum class Type { kBool, kInt, kSize, kFloat, kDouble, kString, kChoice };

  std::string name;   // "seed-distance"; the flag is --seed-distance
  std::string help;   // one sentence, units included
  std::string group;  // the struct it is declared in ("mask", "background")
  Type type = Type::kDouble;
  // Inclusive unless the *_open flag says otherwise; unset: unbounded.
  std::optional<double> min, max;
  bool min_open = false, max_open = false;
  std::vector<std::string> choices;  // kChoice: the names, in enum order
  // The field in `root` (kBool: bool*, kInt: int*, kSize: size_t*,
  // kFloat: float*, kDouble: double*, kString: std::string*; kChoice: the
  // enum, through the two below).
  std::function<void*(void* root)> locate;
  // kChoice only: the field's name, and setting it from a name.
  std::function<std::string(const void* root)> choice_get;
  std::function<bool(void* root, const std::string& name)> choice_set;

  // Shorthands for the declaration (chained after Add).
  OptionField& AtLeast(double value) { return Min(value, false); }
  OptionField& Above(double value) { return Min(value, true); }
  OptionField& AtMost(double value) { return Max(value, false); }
  OptionField& Below(double value) { return Max(value, true); }
  OptionField& Range(double low, double high) {
    return AtLeast(low).AtMost(high);
  }

  // The field's value in `root` as text ("8", "0.55", "true", "affine").
  std::string ValueText(const void* root) const;
  // The range as words ("> 0", "0 to 1", "") for help texts.
  std::string RangeText() const;
  // Whether the value in `root` is inside the declared range; else an
  // error naming the field.
  bool CheckRange(const void* root, std::string* error) const;

 private:
  OptionField& Min(double value, bool open) {
    min = value;
    min_open = open;
    return *this;
  }
  OptionField& Max(double value, bool open) {
    max = value;
    max_open = open;
    return *this;
  }
};

template <typename Options>
class OptionSet {
 public:
  // `group`: the name fields are shown under ("mask").
  explicit OptionSet(std::string group = "") : group_(std::move(group)) {}

  // A bool, int, size_t, float, double or std::string field. The returned
  // reference is for chaining the range; it is valid until the next Add.
  template <typename T>
  OptionField& Add(const std::string& name, T Options::*member,
                   const std::string& help) {
    static_assert(std::is_same_v<T, bool> || std::is_same_v<T, int> ||
                      std::is_same_v<T, size_t> || std::is_same_v<T, float> ||
                      std::is_same_v<T, double> ||
                      std::is_same_v<T, std::string>,
                  "an option is bool, int, size_t, float, double or "
                  "std::string (enums: AddChoice)");
    OptionField field = NewField(name, help);
    if constexpr (std::is_same_v<T, bool>)
      field.type = OptionField::Type::kBool;
    if constexpr (std::is_same_v<T, int>) field.type = OptionField::Type::kInt;
    if constexpr (std::is_same_v<T, size_t>)
      field.type = OptionField::Type::kSize;
    if constexpr (std::is_same_v<T, float>)
      field.type = OptionField::Type::kFloat;
    if constexpr (std::is_same_v<T, double>)
      field.type = OptionField::Type::kDouble;
    if constexpr (std::is_same_v<T, std::string>)
      field.type = OptionField::Type::kString;
    field.locate = [member](void* root) -> void* {
      return &(static_cast<Options*>(root)->*member);
    };
    fields_.push_back(std::move(field));
    return fields_.back();
  }

  // An enum field, by its names (`names[i]` is the enumerator of value i).
  template <typename Enum>
  OptionField& AddChoice(const std::string& name, Enum Options::*member,
                         std::vector<std::string> names,
                         const std::string& help) {
    static_assert(std::is_enum_v<Enum>, "AddChoice takes an enum field");
    OptionField field = NewField(name, help);
    field.type = OptionField::Type::kChoice;
    field.choices = names;
    field.locate = [member](void* root) -> void* {
      return &(static_cast<Options*>(root)->*member);
    };
    field.choice_get = [member, names](const void* root) {
      const int index =
          static_cast<int>(static_cast<const Options*>(root)->*member);
      return index >= 0 && index < static_cast<int>(names.size())
                 ? names[index]
                 : std::to_string(index);
    };
    field.choice_set = [member, names](void* root, const std::string& text) {
      for (size_t i = 0; i < names.size(); ++i) {
        if (names[i] != text) continue;
        static_cast<Options*>(root)->*member = static_cast<Enum>(i);
        return true;
      }
      return false;
    };
    fields_.push_back(std::move(field));
    return fields_.back();
  }

  // The fields of a nested options struct, declared by its own
  // DescribeOptions; their names get "PREFIX-" in front (none when the
  // prefix is empty) and their group is the prefix.
  template <typename Sub>
  void Include(const std::string& prefix, Sub Options::*member) {
    OptionSet<Sub> nested(prefix.empty() ? group_ : prefix);
    DescribeOptions(&nested);
    for (OptionField field : nested.fields()) {
      if (!prefix.empty()) field.name = prefix + "-" + field.name;
      field.locate = [member, inner = field.locate](void* root) {
        return inner(&(static_cast<Options*>(root)->*member));
      };
      if (field.choice_get) {
        field.choice_get = [member, inner = field.choice_get](const void* r) {
          return inner(&(static_cast<const Options*>(r)->*member));
        };
        field.choice_set = [member, inner = field.choice_set](
                               void* r, const std::string& text) {
          return inner(&(static_cast<Options*>(r)->*member), text);
        };
      }
      fields_.push_back(std::move(field));
    }
  }

  const std::vector<OptionField>& fields() const { return fields_; }
  const std::string& group() const { return group_; }

 private:
  OptionField NewField(const std::string& name, const std::string& help) {
    OptionField field;
    field.name = name;
    field.help = help;
    field.group = group_;
    return field;
  }

  std::string group_;
  std::vector<OptionField> fields_;
};

// The declared fields of an options struct (its DescribeOptions).
template <typename Options>
OptionSet<Options> DeclaredOptions(const std::string& group = "") {
  OptionSet<Options> set(group);
  DescribeOptions(&set);
  return set;
}

// Every declared field of `options` inside its range; else false and an
// error naming the first that is not ("mask: seed-distance = -1: must be
// > 0"). For Check().
template <typename Options>
bool CheckDeclaredRanges(const Options& options, std::string* error) {
  static const OptionSet<Options> set = DeclaredOptions<Options>();
  for (const OptionField& field : set.fields())
    if (!field.CheckRange(&options, error)) return false;
  return true;
}

}  // namespace ento3d
