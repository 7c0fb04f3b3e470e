// Camera orbit, pan and zoom in double precision, as the scene stores the camera.
#include "orbit_camera.h"

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

namespace procsdf::cli {
namespace {

// Rodrigues' rotation of v about the unit axis k.
glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& k, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return v * c + glm::cross(k, v) * s + k * glm::dot(k, v) * (1 - c);
}

constexpr double kPoleMargin = 0.01;  // radians kept between the view direction and +-up

}  // namespace

void orbit_camera(Camera& camera, double yaw, double pitch) {
  const glm::dvec3 up = glm::normalize(camera.up);
  glm::dvec3 offset = camera.position - camera.target;
  const double distance = glm::length(offset);
  offset = rotate(offset, up, -yaw);
  // Angle from +up to the offset, limited so the camera never reaches a pole.
  const double polar = std::acos(std::clamp(glm::dot(offset / distance, up), -1.0, 1.0));
  const double wanted = std::clamp(polar - pitch, kPoleMargin, M_PI - kPoleMargin);
  const glm::dvec3 right = glm::normalize(glm::cross(up, offset));
  offset = rotate(offset, right, wanted - polar);
  camera.position = camera.target + glm::normalize(offset) * distance;
}

void pan_camera(Camera& camera, double dx, double dy) {
  const glm::dvec3 forward = glm::normalize(camera.target - camera.position);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, camera.up));
  const glm::dvec3 view_up = glm::cross(right, forward);
  const double distance = glm::length(camera.target - camera.position);
  const double view_height = 2 * distance * std::tan(glm::radians(camera.fov_y) / 2);
  // Dragging right moves the scene right, so the camera goes left; likewise up.
  const glm::dvec3 move = (-dx * right + dy * view_up) * view_height;
  camera.position += move;
  camera.target += move;
}

void zoom_camera(Camera& camera, double steps) {
  const glm::dvec3 offset = camera.position - camera.target;
  const double distance = std::max(glm::length(offset) * std::pow(0.9, steps), 1e-4);
  camera.position = camera.target + glm::normalize(offset) * distance;
}

}  // namespace procsdf::cli
