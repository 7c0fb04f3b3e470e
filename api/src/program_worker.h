// Builds a new program for a structural scene edit on a worker thread (glslang, reflection check,
// pipeline creation: vk::Renderer::prepare_program), so a LiveSession's owner keeps rendering and
// presenting the old program meanwhile. One job at a time; the owner's thread collects the result
// and swaps it in. Private to the API library (live_session.cpp).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <thread>

#include "procsdf/compiled_scene.h"
#include "procsdf/vk/renderer.h"

namespace procsdf {

class ProgramWorker {
 public:
  // `on_done` runs on the worker thread when a job finishes (a viewer wakes its event wait).
  explicit ProgramWorker(vk::Renderer& renderer, std::function<void()> on_done = {})
      : renderer_(renderer), on_done_(std::move(on_done)) {}
  ~ProgramWorker();  // waits for a running job: it uses the renderer
  ProgramWorker(const ProgramWorker&) = delete;
  ProgramWorker& operator=(const ProgramWorker&) = delete;

  bool busy() const { return thread_.joinable(); }
  // Starts preparing `scene`; only when !busy().
  void start(CompiledScene scene);

  struct Finished {
    std::uint64_t source_hash = 0;  // of the scene the job was given
    Result<vk::PreparedProgram> program;
    double ms = 0;                  // the job's wall time
  };
  // The finished job, once, or nothing while it runs (or when none was started).
  std::optional<Finished> take();

 private:
  vk::Renderer& renderer_;
  std::function<void()> on_done_;
  std::thread thread_;
  std::atomic<bool> done_ = false;
  std::optional<Finished> result_;  // written by the worker before done_, read after
};

}  // namespace procsdf
