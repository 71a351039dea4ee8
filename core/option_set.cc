#include "core/option_set.h"

#include <sstream>

#include "core/error.h"

namespace ento3d {
namespace {

std::string NumberText(double value) {
  std::ostringstream out;
  out.precision(15);
  out << value;
  return out.str();
}

}  // namespace

std::string OptionField::ValueText(const void* root) const {
  void* field = locate(const_cast<void*>(root));
  switch (type) {
    case Type::kBool:
      return *static_cast<const bool*>(field) ? "true" : "false";
    case Type::kInt:
      return std::to_string(*static_cast<const int*>(field));
    case Type::kSize:
      return std::to_string(*static_cast<const size_t*>(field));
    case Type::kFloat:
      return NumberText(*static_cast<const float*>(field));
    case Type::kDouble:
      return NumberText(*static_cast<const double*>(field));
    case Type::kString:
      return *static_cast<const std::string*>(field);
    case Type::kChoice:
      return choice_get(root);
  }
  return "";
}

std::string OptionField::RangeText() const {
  if (min && max && !min_open && !max_open)
    return StrCat(NumberText(*min), " to ", NumberText(*max));
  std::string text;
  if (min) text = StrCat(min_open ? "> " : ">= ", NumberText(*min));
  if (max) {
    if (!text.empty()) text += " and ";
    text += StrCat(max_open ? "< " : "<= ", NumberText(*max));
  }
  return text;
}

bool OptionField::CheckRange(const void* root, std::string* error) const {
  void* field = locate(const_cast<void*>(root));
  double value = 0;
  switch (type) {
    case Type::kInt:
      value = *static_cast<const int*>(field);
      break;
    case Type::kSize:
      value = static_cast<double>(*static_cast<const size_t*>(field));
      break;
    case Type::kFloat:
      value = *static_cast<const float*>(field);
      break;
    case Type::kDouble:
      value = *static_cast<const double*>(field);
      break;
    default:
      return true;
  }
  bool inside = std::isfinite(value);
  if (min) inside = inside && (min_open ? value > *min : value >= *min);
  if (max) inside = inside && (max_open ? value < *max : value <= *max);
  if (inside) return true;
  const std::string range = RangeText();
  *error = StrCat(name, " = ", ValueText(root), ": must be ",
                  range.empty() ? "a finite number" : range);
  return false;
}

}  // namespace ento3d
