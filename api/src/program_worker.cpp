// The worker thread of ProgramWorker.
#include "program_worker.h"

namespace procsdf {

ProgramWorker::~ProgramWorker() {
  if (thread_.joinable()) thread_.join();
}

void ProgramWorker::start(CompiledScene scene) {
  done_ = false;
  result_.reset();
  thread_ = std::thread([this, scene = std::move(scene)] {
    const auto start = std::chrono::steady_clock::now();
    Result<vk::PreparedProgram> program = renderer_.prepare_program(scene);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    result_.emplace(Finished{scene.source_hash, std::move(program), ms});
    done_.store(true, std::memory_order_release);
    if (on_done_) on_done_();
  });
}

std::optional<ProgramWorker::Finished> ProgramWorker::take() {
  if (!thread_.joinable() || !done_.load(std::memory_order_acquire)) return std::nullopt;
  thread_.join();
  std::optional<Finished> out = std::move(result_);
  result_.reset();
  return out;
}

}  // namespace procsdf
