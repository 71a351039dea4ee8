// Throughput of dense DAISY descriptors (megapixels per second) and the
// memory they take, at the reference paper's 5 MP and at 1 MP, masked and
// unmasked. Google Benchmark; run build/bench/daisy_descriptor_bench.
// Its flags are Google Benchmark's own (--help lists them); unlike
// BENCHMARK_MAIN, an unknown flag exits with 2, as the other benches do.
#include <thread>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "daisy_mvs/daisy_descriptor.h"

namespace ento3d {
namespace {

cv::Mat Texture(int width, int height) {
  cv::Mat noise(height, width, CV_32F);
  cv::RNG rng(11);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::Mat coarse, gray;
  cv::GaussianBlur(noise, coarse, cv::Size(0, 0), 3.0);
  cv::Mat image = 0.5 * noise + 2.0 * (coarse - 127.0) + 100.0;
  image.convertTo(gray, CV_8U);
  return gray;
}

// Arguments: width, height, masked share in percent (an ellipse).
void BM_DenseDaisy(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const int height = static_cast<int>(state.range(1));
  const cv::Mat gray = Texture(width, height);
  cv::Mat mask;
  if (state.range(2) < 100) {
    mask = cv::Mat::zeros(height, width, CV_8U);
    const double share = state.range(2) / 100.0;
    // An ellipse covering `share` of the frame.
    const double scale = std::sqrt(share * 4.0 / M_PI);
    cv::ellipse(mask, cv::Point(width / 2, height / 2),
                cv::Size(static_cast<int>(scale * width / 2),
                         static_cast<int>(scale * height / 2)),
                0, 0, 360, cv::Scalar(255), -1);
  }
  const DaisyOptions options;
  size_t bytes = 0;
  for (auto _ : state) {
    const DenseDaisy dense =
        ComputeDenseDaisy(gray, mask, cv::Rect(0, 0, width, height), options);
    bytes = dense.MemoryBytes();
    benchmark::DoNotOptimize(dense.data.get());
  }
  const double megapixels = width * static_cast<double>(height) / 1e6;
  state.counters["MP_per_s"] = benchmark::Counter(
      megapixels, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["MB_out"] = bytes / 1e6;
  state.counters["cores"] = std::thread::hardware_concurrency();
}

BENCHMARK(BM_DenseDaisy)
    ->Args({1024, 1024, 100})
    ->Args({2736, 1824, 100})
    ->Args({2736, 1824, 25})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace ento3d

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);  // --help: prints the flags, exits 0
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
