// Materials on the device, through the material-test kernel: each material's sampling agrees
// with its pdf (a chi-square test over the sphere of directions), the weights it returns equal
// f cos / pdf from its evaluation, and the smooth dielectric follows Fresnel and Snell exactly.
#include <doctest/doctest.h>

#include <cmath>

#include "procsdf/generator.h"
#include "procsdf/vk/probe.h"
#include "test_support.h"

using namespace procsdf;

namespace {

using Float4 = std::array<float, 4>;

Scene material_scene(const std::string& material_json) {
  return test::load_text(R"({ "materials": { "m": )" + material_json + R"( },
    "nodes": { "s": { "type": "sphere" }, "o": { "type": "object", "input": "s", "material": "m" } },
    "objects": ["o"] })");
}

struct Samples {
  std::vector<glm::dvec3> direction;
  std::vector<double> pdf;
  std::vector<glm::dvec3> weight;
  std::vector<bool> scattered;
};

Samples draw(vk::VulkanContext& ctx, const CompiledScene& kernel, glm::dvec3 wo, bool inside, std::uint32_t n) {
  std::vector<Float4> buffer(1 + 2 * std::size_t(n));
  buffer[0] = {float(wo.x), float(wo.y), float(wo.z), inside ? 1.0f : 0.0f};
  auto out = vk::run_buffer_kernel(ctx, kernel, buffer, n, 0);
  INFO(out.error_text());
  REQUIRE(out.ok());
  Samples s;
  for (std::uint32_t i = 0; i < n; ++i) {
    const Float4& a = (*out)[1 + 2 * i];
    const Float4& b = (*out)[2 + 2 * i];
    s.direction.emplace_back(a[0], a[1], a[2]);
    s.pdf.push_back(a[3]);
    s.weight.emplace_back(b[0], b[1], b[2]);
    s.scattered.push_back(b[3] > 0.5f);
  }
  return s;
}

// (f_cos, pdf) of the material for each wi.
std::vector<Float4> evaluate(vk::VulkanContext& ctx, const CompiledScene& kernel, glm::dvec3 wo,
                             const std::vector<glm::dvec3>& wi) {
  std::vector<Float4> buffer(1 + wi.size());
  buffer[0] = {float(wo.x), float(wo.y), float(wo.z), 0.0f};
  for (std::size_t i = 0; i < wi.size(); ++i) buffer[1 + i] = {float(wi[i].x), float(wi[i].y), float(wi[i].z), 0};
  auto out = vk::run_buffer_kernel(ctx, kernel, buffer, std::uint32_t(wi.size()), 1);
  REQUIRE(out.ok());
  return std::vector<Float4>(out->begin() + 1, out->end());
}

glm::dvec3 spherical(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// Upper quantile of the chi-square distribution by the Wilson-Hilferty approximation.
double chi2_critical(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

constexpr int kThetaBins = 16, kPhiBins = 32;

// Expected counts per (theta, phi) bin over the upper hemisphere: the pdf the material reports,
// integrated over each bin by a 16x16 midpoint rule in (theta, phi) with the sin(theta) Jacobian
// (fine enough for the narrow lobe of roughness 0.2).
std::vector<double> expected_counts(vk::VulkanContext& ctx, const CompiledScene& kernel, glm::dvec3 wo,
                                    std::size_t n, double* albedo = nullptr) {
  const int sub = 16;
  std::vector<glm::dvec3> dirs;
  std::vector<double> area;
  for (int t = 0; t < kThetaBins; ++t)
    for (int p = 0; p < kPhiBins; ++p)
      for (int a = 0; a < sub; ++a)
        for (int b = 0; b < sub; ++b) {
          const double dtheta = 0.5 * M_PI / kThetaBins / sub, dphi = 2 * M_PI / kPhiBins / sub;
          const double theta = (t * sub + a + 0.5) * dtheta, phi = (p * sub + b + 0.5) * dphi;
          dirs.push_back(spherical(theta, phi));
          area.push_back(std::sin(theta) * dtheta * dphi);
        }
  const std::vector<Float4> eval = evaluate(ctx, kernel, wo, dirs);
  std::vector<double> expected(kThetaBins * kPhiBins, 0.0);
  for (std::size_t i = 0; i < dirs.size(); ++i) expected[i / (sub * sub)] += eval[i][3] * area[i] * double(n);
  if (albedo) {
    *albedo = 0;
    for (std::size_t i = 0; i < dirs.size(); ++i) *albedo += eval[i][0] * area[i];
  }
  return expected;
}

void chi_square_test(vk::VulkanContext& ctx, const std::string& material_json, glm::dvec3 wo) {
  CAPTURE(material_json);
  CAPTURE(wo.z);
  const Scene scene = material_scene(material_json);
  auto kernel = compile_scene(scene, GeneratorOptions{KernelKind::MaterialTest});
  REQUIRE(kernel.ok());
  const std::uint32_t n = 200000;
  const Samples s = draw(ctx, *kernel, wo, false, n);
  std::vector<double> observed(kThetaBins * kPhiBins, 0.0);
  std::size_t valid = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!s.scattered[i]) continue;
    const glm::dvec3 d = s.direction[i];
    REQUIRE(d.z > -1e-6);  // reflection only
    ++valid;
    const double theta = std::acos(std::clamp(d.z, -1.0, 1.0));
    double phi = std::atan2(d.y, d.x);
    if (phi < 0) phi += 2 * M_PI;
    const int t = std::min(kThetaBins - 1, int(theta / (0.5 * M_PI) * kThetaBins));
    const int p = std::min(kPhiBins - 1, int(phi / (2 * M_PI) * kPhiBins));
    observed[t * kPhiBins + p] += 1;
  }
  const std::vector<double> expected = expected_counts(ctx, *kernel, wo, n);
  // The pdf integrates to the probability that a sample is valid (absorbed ones are dropped).
  double total_expected = 0;
  for (double e : expected) total_expected += e;
  CHECK(std::abs(total_expected - double(valid)) <= 0.01 * n + 5 * std::sqrt(double(n)));
  // Pool bins with too few expected samples (the chi-square approximation needs about 5).
  double chi2 = 0, pooled_o = 0, pooled_e = 0;
  int bins = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (expected[i] < 5) {
      pooled_o += observed[i];
      pooled_e += expected[i];
      continue;
    }
    chi2 += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
    ++bins;
  }
  if (pooled_e >= 5) {
    chi2 += (pooled_o - pooled_e) * (pooled_o - pooled_e) / pooled_e;
    ++bins;
  }
  // Significance 1e-4 per test (z = 3.72): a failure is a real disagreement, not bad luck. The
  // midpoint integration of the pdf adds a small bias, negligible at these bin sizes.
  const double critical = chi2_critical(bins - 1, 3.72);
  INFO("chi2 " << chi2 << " over " << bins << " bins, critical " << critical);
  CHECK(chi2 < critical);

  // The weight a sample carries is f cos / pdf of the material's own evaluation.
  std::vector<glm::dvec3> wi;
  std::vector<std::size_t> which;
  for (std::size_t i = 0; i < n && wi.size() < 2000; ++i)
    if (s.scattered[i] && s.direction[i].z > 0.01) {
      wi.push_back(s.direction[i]);
      which.push_back(i);
    }
  const std::vector<Float4> eval = evaluate(ctx, *kernel, wo, wi);
  int bad = 0;
  for (std::size_t k = 0; k < wi.size(); ++k) {
    const std::size_t i = which[k];
    const double pdf = eval[k][3];
    if (!(std::abs(pdf - s.pdf[i]) <= 1e-3 * std::max(1.0, pdf))) ++bad;  // NaN counts as bad
    for (int c = 0; c < 3; ++c)
      if (!(std::abs(eval[k][c] / pdf - s.weight[i][c]) <= 1e-3 * std::max(1.0, s.weight[i][c]))) ++bad;
  }
  CHECK(bad == 0);
}

}  // namespace

TEST_CASE("materials: diffuse sampling follows cos/pi - checked analytically and by chi-square") {
  auto ctx = test::make_context();
  const Scene scene = material_scene(R"({ "type": "diffuse", "color": [0.5, 0.6, 0.7] })");
  auto kernel = compile_scene(scene, GeneratorOptions{KernelKind::MaterialTest});
  REQUIRE(kernel.ok());
  const Samples s = draw(*ctx, *kernel, glm::normalize(glm::dvec3(0.3, 0.2, 1)), false, 20000);
  for (std::size_t i = 0; i < s.pdf.size(); ++i) {
    REQUIRE(s.scattered[i]);
    CHECK(s.pdf[i] == doctest::Approx(std::max(0.0, s.direction[i].z) / M_PI).epsilon(1e-4));
    CHECK(s.weight[i].y == doctest::Approx(0.6).epsilon(1e-6));
  }
  chi_square_test(*ctx, R"({ "type": "diffuse", "color": [0.5, 0.6, 0.7] })", glm::dvec3(0, 0, 1));
  test::check_validation_clean(*ctx);
}

TEST_CASE("materials: rough metal (GGX with visible normals) sampling agrees with its pdf") {
  auto ctx = test::make_context();
  for (const char* roughness : {"0.2", "0.5", "0.9"})
    for (double angle : {0.0, 50.0, 80.0}) {
      const double a = angle * M_PI / 180;
      chi_square_test(*ctx, std::string(R"({ "type": "metal", "color": [0.9, 0.8, 0.7], "roughness": )") +
                                roughness + " }",
                      glm::dvec3(std::sin(a), 0, std::cos(a)));
    }
  test::check_validation_clean(*ctx);
}

TEST_CASE("materials: rough metal weights never exceed 1 - and their mean is the albedo") {
  auto ctx = test::make_context();
  const Scene scene = material_scene(R"({ "type": "metal", "color": [1, 1, 1], "roughness": 0.6 })");
  auto kernel = compile_scene(scene, GeneratorOptions{KernelKind::MaterialTest});
  REQUIRE(kernel.ok());
  for (double angle : {0.0, 45.0, 85.0}) {
    CAPTURE(angle);
    const double a = angle * M_PI / 180;
    const glm::dvec3 wo(std::sin(a), 0, std::cos(a));
    const std::uint32_t n = 50000;
    const Samples s = draw(*ctx, *kernel, wo, false, n);
    double mean = 0;
    for (std::size_t i = 0; i < s.weight.size(); ++i) {
      CHECK(s.weight[i].x <= 1.0 + 1e-5);
      if (s.scattered[i]) mean += s.weight[i].x;
    }
    mean /= double(n);
    // The directional albedo, integrated from the evaluation alone: the sampled weights must be
    // an unbiased estimate of it (weights lie in [0, 1], so the standard error is below 0.5/sqrt(n)).
    double albedo = 0;
    expected_counts(*ctx, *kernel, wo, 1, &albedo);
    INFO("sampled mean " << mean << ", integrated albedo " << albedo);
    CHECK(albedo <= 1.0 + 1e-3);
    CHECK(std::abs(mean - albedo) <= 5 * 0.5 / std::sqrt(double(n)) + 2e-3);
  }
}

TEST_CASE("materials: smooth dielectric reflects with the Fresnel probability and refracts by Snell") {
  auto ctx = test::make_context();
  const Scene scene = material_scene(R"({ "type": "dielectric", "color": [1, 1, 1], "ior": 1.5 })");
  auto kernel = compile_scene(scene, GeneratorOptions{KernelKind::MaterialTest});
  REQUIRE(kernel.ok());
  auto fresnel = [](double cos_i, double eta) {
    const double sin2_t = (1 - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1) return 1.0;
    const double cos_t = std::sqrt(1 - sin2_t);
    const double rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    const double rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    return 0.5 * (rs * rs + rp * rp);
  };
  for (bool inside : {false, true})
    for (double angle : {0.0, 30.0, 40.0, 60.0, 85.0}) {
      CAPTURE(inside);
      CAPTURE(angle);
      const double a = angle * M_PI / 180;
      const glm::dvec3 wo(std::sin(a), 0, std::cos(a));
      const double eta = inside ? 1 / 1.5 : 1.5;
      const std::uint32_t n = 40000;
      const Samples s = draw(*ctx, *kernel, wo, inside, n);
      double reflected = 0;
      for (std::uint32_t i = 0; i < n; ++i) {
        REQUIRE(s.scattered[i]);
        const glm::dvec3 d = s.direction[i];
        if (d.z > 0) {
          ++reflected;
          CHECK(d.x == doctest::Approx(-wo.x).epsilon(1e-4));
          CHECK(s.weight[i].x == doctest::Approx(1.0));
        } else {
          // Snell: sin(theta_t) = sin(theta_i) / eta, on the other side, in the plane of incidence.
          CHECK(-d.x == doctest::Approx(wo.x / eta).epsilon(1e-4));
          CHECK(s.weight[i].x == doctest::Approx(1.0 / (eta * eta)).epsilon(1e-5));
        }
      }
      const double f = fresnel(std::cos(a), eta);
      // Binomial: 5 standard deviations of the reflected count.
      CHECK(std::abs(reflected - f * n) <= 5 * std::sqrt(n * f * (1 - f)) + 1e-9);
    }
  test::check_validation_clean(*ctx);
}
