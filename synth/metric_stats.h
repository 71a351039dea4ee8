// Summary statistics shared by the metrics: distances or errors summarised
// as count, mean, median, RMS and maximum, and the precision / recall /
// F-score arithmetic of the DTU and Tanks-and-Temples protocols.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace ento3d {

struct ErrorStats {
  size_t count = 0;     // values summarised
  double mean = 0.0;    // NaN when count == 0
  double median = 0.0;  // NaN when count == 0
  double rms = 0.0;     // NaN when count == 0
  double max = 0.0;     // NaN when count == 0
};

// Summarises `values` (taken by value: the median reorders them).
ErrorStats Summarize(std::vector<double> values);
ErrorStats Summarize(const std::vector<float>& values);

// Share of `values` that are <= threshold; NaN when `values` is empty.
double ShareWithin(const std::vector<float>& values, double threshold);

// Harmonic mean of precision and recall; 0 when either is 0 or NaN.
double FScore(double precision, double recall);

// Precision, completeness (recall) and F-score at one threshold.
struct ThresholdScores {
  double tau_mm = 0.0;        // the threshold, millimetres
  double precision = 0.0;     // share of reconstructed points within tau
  double completeness = 0.0;  // share of true surface samples within tau
  double fscore = 0.0;        // harmonic mean of the two
};

ThresholdScores ScoreAtThreshold(const std::vector<float>& accuracy_mm,
                                 const std::vector<float>& completeness_mm,
                                 double tau_mm);

// The name of a part label: SpecimenPartName() for the synthetic parts
// (synth/truth_io.h), "label N" for any other.
std::string PartLabelName(int label);

}  // namespace ento3d
