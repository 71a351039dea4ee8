// Small helpers shared by the adjustments: loss functions, solver options
// and the summary fields Ceres fills.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "core/camera.h"
#include "sfm/adjustment_report.h"

namespace ento3d {

// "cauchy", "huber" or "none" (nullptr); throws OptionError otherwise.
ceres::LossFunction* MakeLoss(const std::string& name, double scale);
bool IsKnownLoss(const std::string& name);

// Levenberg-Marquardt with a Schur complement (points eliminated first),
// stopping when the cost changes by less than `function_tolerance` of it.
constexpr double kTightFunctionTolerance = 1e-10;
ceres::Solver::Options MakeSolverOptions(
    int max_iterations, int num_threads,
    double function_tolerance = kTightFunctionTolerance);

// Indices of the camera parameters that stay fixed.
std::vector<int> FixedCameraParams(const Camera& camera, bool refine_focal,
                                   bool refine_principal_point,
                                   bool refine_extra);

// Sets a SubsetManifold for the fixed indices, or makes the block constant
// when all are fixed.
void HoldParameters(ceres::Problem* problem, double* block, int size,
                    const std::vector<int>& fixed);

// Solves and records iterations, termination and time in `report`.
// Returns whether the solution is usable.
bool SolveAndRecord(int max_iterations, int num_threads,
                    ceres::Problem* problem, AdjustmentReport* report,
                    double function_tolerance = kTightFunctionTolerance);

}  // namespace ento3d
