// The default hit threshold converges to the truth. The footprint threshold (a tenth of a pixel's
// cone at the first sample) widens silhouettes; it shrinks as a pixel's samples accumulate
// (glsl_templates/integrator.glsl, footprint_decay), so its bias falls with the noise rather than
// leaving a floor under it. The truth is the renderer at its most accurate settings (a fixed
// threshold, plain steps, every pixel every sample), which tests/test_reference_tracer.cpp holds
// to the independent CPU path tracer.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "procsdf/vk/renderer.h"
#include "test_support.h"

using namespace procsdf;

namespace {

Scene truth_settings(Scene scene) {
  scene.render.footprint_threshold = false;
  scene.render.relaxation = 1;
  scene.render.adaptive_threshold = 0;
  return scene;
}

}  // namespace

TEST_CASE("hit threshold: the default render's error against the truth falls with the noise and has no floor") {
  auto context = test::make_context();
  // The default scene (a sphere on a plane): its silhouettes against the sky and the floor are
  // where a threshold's bias shows.
  Scene scene = test::load_sample("default.json");
  scene.render.width = 48;
  scene.render.height = 32;
  scene.render.seed = 1;
  Scene truth = truth_settings(scene);
  truth.render.samples = 4096;
  truth.render.seed = 77;  // its noise independent of the renders'
  const ImageRGBA32F reference = test::render_scene(*context, truth);
  std::vector<double> counts, default_error, fixed_error;
  for (int n : {16, 64, 256, 1024}) {
    Scene by_default = scene;
    by_default.render.samples = n;
    Scene fixed = truth_settings(by_default);
    counts.push_back(n);
    default_error.push_back(test::rmse(test::render_scene(*context, by_default), reference));
    fixed_error.push_back(test::rmse(test::render_scene(*context, fixed), reference));
    INFO(n << " samples: RMSE against the truth, default " << default_error.back() << ", fixed threshold "
           << fixed_error.back());
    // The fixed threshold's error is noise (and the truth's own); the default's is the same
    // within 20%, at every count: a threshold that kept its first sample's size had 4.1x it at
    // 256 samples and 7.7x at 1,024, its bias a floor (RMSE 0.0073).
    CHECK(default_error.back() <= 1.2 * fixed_error.back());
  }
  const double slope = test::log_slope(counts, default_error);
  INFO("fitted slope of the default's error " << slope);
  // -0.5 for noise alone; the truth's own noise (a quarter of the variance at 1,024) flattens
  // it to about -0.47.
  CHECK(slope <= -0.4);
  CHECK(slope >= -0.6);
  test::check_validation_clean(*context);
}
