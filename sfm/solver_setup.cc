#include "sfm/solver_setup.h"

#include <chrono>

#include "core/error.h"

namespace ento3d {

bool IsKnownLoss(const std::string& name) {
  return name == "cauchy" || name == "huber" || name == "none";
}

ceres::LossFunction* MakeLoss(const std::string& name, double scale) {
  if (name == "cauchy") return new ceres::CauchyLoss(scale);
  if (name == "huber") return new ceres::HuberLoss(scale);
  if (name == "none") return nullptr;
  throw OptionError(StrCat("loss '", name, "': use cauchy, huber or none"));
}

ceres::Solver::Options MakeSolverOptions(int max_iterations, int num_threads,
                                         double function_tolerance) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.max_num_iterations = max_iterations;
  options.num_threads = num_threads;
  options.function_tolerance = function_tolerance;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-10;
  options.minimizer_progress_to_stdout = false;
  options.logging_type = ceres::SILENT;
  return options;
}

std::vector<int> FixedCameraParams(const Camera& camera, bool refine_focal,
                                   bool refine_principal_point,
                                   bool refine_extra) {
  std::vector<int> fixed;
  VisitCameraModel(camera.model_id, [&](auto m) {
    using Model = decltype(m);
    for (int i = 0; i < Model::kNumParams; ++i) {
      const bool focal =
          i == Model::kFocalIndices[0] || i == Model::kFocalIndices[1];
      const bool principal =
          i == Model::kPrincipalIndices[0] || i == Model::kPrincipalIndices[1];
      const bool extra = i >= Model::kExtraOffset;
      if ((focal && !refine_focal) || (principal && !refine_principal_point) ||
          (extra && !refine_extra)) {
        fixed.push_back(i);
      }
    }
  });
  return fixed;
}

void HoldParameters(ceres::Problem* problem, double* block, int size,
                    const std::vector<int>& fixed) {
  if (static_cast<int>(fixed.size()) >= size) {
    problem->SetParameterBlockConstant(block);
  } else if (!fixed.empty()) {
    problem->SetManifold(block, new ceres::SubsetManifold(size, fixed));
  }
}

bool SolveAndRecord(int max_iterations, int num_threads,
                    ceres::Problem* problem, AdjustmentReport* report,
                    double function_tolerance) {
  report->residual_blocks = problem->NumResidualBlocks();
  const auto start = std::chrono::steady_clock::now();
  ceres::Solver::Summary summary;
  ceres::Solve(
      MakeSolverOptions(max_iterations, num_threads, function_tolerance),
      problem, &summary);
  report->solve_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  report->iterations = static_cast<int>(summary.iterations.size());
  report->termination = summary.BriefReport();
  return summary.IsSolutionUsable();
}

}  // namespace ento3d
