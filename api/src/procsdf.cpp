// The embedding API over core and vk_backend: the scene builder, the Renderer facade (one context,
// one vk::Renderer, the scene and its compiled layout for parameter edits) and frame tracks.
#include "procsdf/procsdf.h"

#include <charconv>
#include <cstdio>

#include "procsdf/generator.h"
#include "procsdf/vk/context.h"
#include "renderer_state.h"

namespace procsdf {

// ---- SceneBuilder ---------------------------------------------------------------------------

SceneBuilder::SceneBuilder() = default;

SceneBuilder& SceneBuilder::custom(std::string file, std::string glsl) {
  custom_sources_.push_back(CustomSource{std::move(file), std::move(glsl)});
  CustomTypes types = make_type_registry(custom_sources_);  // all files at once: duplicates show
  custom_errors_ = std::move(types.errors);
  scene_.types = std::move(types.registry);
  return *this;
}

SceneBuilder& SceneBuilder::node(std::string name, std::string type, std::vector<std::string> inputs) {
  last_ = name;
  Node n;
  n.name = std::move(name);
  n.type = std::move(type);
  n.inputs = std::move(inputs);
  if (const NodeType* t = scene_.registry().find_node_type(n.type)) {
    for (const ParamSpec& p : t->params) n.params.push_back(ParamValue{p.default_value, {}});
  }  // an unknown type is left for validate_scene, which lists the known ones
  scene_.nodes.push_back(std::move(n));
  return *this;
}

SceneBuilder& SceneBuilder::material(std::string name, std::string type) {
  last_ = name;
  Material m;
  m.name = std::move(name);
  m.type = std::move(type);
  if (const MaterialType* t = scene_.registry().find_material_type(m.type)) {
    for (const ParamSpec& p : t->params) m.params.push_back(ParamValue{p.default_value, {}});
  }
  scene_.materials.push_back(std::move(m));
  return *this;
}

SceneBuilder& SceneBuilder::param(std::string_view name, const glm::dvec3& value) {
  if (last_.empty()) {
    errors_.push_back(make_error("param('" + std::string(name) + "') before any node or material"));
  } else if (Status s = set_parameter(scene_, last_, name, value); !s) {
    errors_.insert(errors_.end(), s.errors().begin(), s.errors().end());
  }
  return *this;
}

SceneBuilder& SceneBuilder::param(std::string_view name, double value) {
  return param(name, glm::dvec3(value, 0, 0));
}

SceneBuilder& SceneBuilder::sphere(std::string name, double radius) {
  return node(std::move(name), "sphere").param("radius", radius);
}

SceneBuilder& SceneBuilder::box(std::string name, const glm::dvec3& size) {
  return node(std::move(name), "box").param("size", size);
}

SceneBuilder& SceneBuilder::plane(std::string name, const glm::dvec3& normal, double offset) {
  return node(std::move(name), "plane").param("normal", normal).param("offset", offset);
}

SceneBuilder& SceneBuilder::translate(std::string name, std::string input, const glm::dvec3& offset) {
  return node(std::move(name), "translate", {std::move(input)}).param("offset", offset);
}

SceneBuilder& SceneBuilder::diffuse(std::string name, const glm::dvec3& color) {
  return material(std::move(name), "diffuse").param("color", color);
}

SceneBuilder& SceneBuilder::object(std::string name, std::string shape, std::string material) {
  scene_.objects.push_back(name);
  node(std::move(name), "object", {std::move(shape)});
  // The material is a name, which set_parameter refuses (it is structure); set it directly.
  scene_.nodes.back().params.assign(1, ParamValue{glm::dvec3(0.0), std::move(material)});
  return *this;
}

SceneBuilder& SceneBuilder::camera(const glm::dvec3& position, const glm::dvec3& target, double fov_y) {
  scene_.camera.position = position;
  scene_.camera.target = target;
  scene_.camera.fov_y = fov_y;
  return *this;
}

SceneBuilder& SceneBuilder::image(int width, int height, int samples) {
  scene_.render.width = width;
  scene_.render.height = height;
  scene_.render.samples = samples;
  return *this;
}

Result<Scene> SceneBuilder::build() const {
  Diagnostics errors = custom_errors_;
  errors.insert(errors.end(), errors_.begin(), errors_.end());
  Diagnostics graph = validate_scene(scene_);
  errors.insert(errors.end(), graph.begin(), graph.end());
  if (scene_.render.width <= 0 || scene_.render.height <= 0 || scene_.render.samples <= 0)
    errors.push_back(make_error("image(" + std::to_string(scene_.render.width) + ", " +
                                std::to_string(scene_.render.height) + ", " +
                                std::to_string(scene_.render.samples) + "): all three must be positive"));
  if (!errors.empty()) return errors;
  return scene_;
}

// ---- Renderer -------------------------------------------------------------------------------

Renderer::Renderer(std::unique_ptr<State> state) : state_(std::move(state)) {}
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;
Renderer::~Renderer() = default;

Result<Renderer> Renderer::create(const Scene& scene, const RendererOptions& options) {
  GeneratorOptions generator;
  generator.generic = options.generic;
  Result<CompiledScene> compiled = compile_scene(scene, generator);  // validates the scene first
  if (!compiled) return compiled.errors();
  return create_validated(scene, std::move(compiled).value(), options);
}

Result<Renderer> Renderer::create(const Scene& scene, CompiledScene program, const RendererOptions& options) {
  if (Diagnostics errors = validate_scene(scene); !errors.empty()) return errors;
  return create_validated(scene, std::move(program), options);
}

Result<Renderer> Renderer::create_validated(const Scene& scene, CompiledScene program, const RendererOptions& options) {
  if (program.generic != options.generic)
    return make_error(std::string("Renderer::create: the program given is ") +
                      (program.generic ? "the generic program" : "the scene's own kernel") +
                      ", and RendererOptions::generic says " + (options.generic ? "generic" : "own"));
  auto state = std::make_unique<State>();
  state->generator.generic = options.generic;
  vk::ContextOptions context_options;
  context_options.device = options.device;
  context_options.validation = options.validation;
  context_options.instance_extensions = options.instance_extensions;
  context_options.presentation = options.presentation;
  auto context = vk::VulkanContext::create(context_options);
  if (!context) return context.errors();
  state->context = std::move(context.value());

  vk::RendererOptions renderer_options;
  renderer_options.tile_size = options.tile_size;
  renderer_options.crop = options.crop;
  renderer_options.disk_cache = options.disk_cache;
  renderer_options.cache_dir = options.cache_dir;
  renderer_options.sky_pass = options.sky_pass;
  renderer_options.view = options.view;
  auto renderer = vk::Renderer::create(*state->context, program, scene.render.width,
                                       scene.render.height, renderer_options);
  if (!renderer) return renderer.errors();
  state->renderer = std::move(renderer.value());
  state->scene = scene;
  state->compiled = std::move(program);
  return Renderer(std::move(state));
}

Status Renderer::set_parameter(std::string_view node, std::string_view param, const glm::dvec3& value) {
  Scene edited = state_->scene;  // edited on a copy, so an error leaves the renderer as it was
  if (Status s = procsdf::set_parameter(edited, node, param, value); !s) return s;
  Result<ParamBlock> block = pack_parameters(edited, state_->compiled);
  if (!block) return block.errors();
  if (Status s = state_->renderer->update_params(*block); !s) return s;
  state_->scene = std::move(edited);
  state_->compiled.params = std::move(block.value());
  return Ok{};
}

Status Renderer::set_parameter(std::string_view node, std::string_view param, double value) {
  return set_parameter(node, param, glm::dvec3(value, 0, 0));
}

Status Renderer::set_scene(const Scene& scene) {
  Result<CompiledScene> compiled = compile_scene(scene, state_->generator);  // validates the scene first
  if (!compiled) return compiled.errors();
  // Values only: a buffer write (which restarts accumulation even when they are equal, as
  // documented). Otherwise set_program, which compiles only a source it has not built: the
  // generic program given another structure takes a new block and nothing else.
  const bool values_only = classify_edit(state_->compiled, *compiled) != EditKind::Structure;
  Status shown = values_only ? state_->renderer->update_params(compiled->params)
                             : state_->renderer->set_program(*compiled);
  if (!shown) return shown;
  state_->scene = scene;
  state_->compiled = std::move(compiled.value());
  return Ok{};
}

Status Renderer::render(std::uint32_t samples, const RenderCallbacks& callbacks) {
  if (samples == 0) samples = static_cast<std::uint32_t>(state_->scene.render.samples);
  return state_->renderer->render(samples, callbacks);
}

Result<ImageRGBA32F> Renderer::read_linear() { return state_->renderer->read_image(); }

OutputSettings Renderer::output_settings() const {
  OutputSettings out;
  out.exposure = state_->scene.render.exposure;
  out.tonemap = state_->scene.render.tonemap == "filmic" ? ToneMap::Filmic : ToneMap::Clamp;
  return out;
}

Result<ImageSRGB8> Renderer::read_srgb8() {
  Result<ImageRGBA32F> linear = read_linear();
  if (!linear) return linear.errors();
  const OutputSettings settings = output_settings();
  ImageSRGB8 out;
  out.width = linear->width;
  out.height = linear->height;
  out.pixels.resize(linear->pixels.size());
  for (std::size_t i = 0; i < linear->pixels.size(); i += 4) {
    for (int c = 0; c < 3; ++c) out.pixels[i + c] = encode_srgb8(linear->pixels[i + c], settings);
    out.pixels[i + 3] = 255;
  }
  return out;
}

Status Renderer::save(const std::string& path, const std::vector<PngText>& png_text) {
  Result<ImageRGBA32F> linear = read_linear();
  if (!linear) return linear.errors();
  OutputSettings settings = output_settings();
  settings.png_text = png_text;
  return save_image(*linear, path, settings);
}

const Scene& Renderer::scene() const { return state_->scene; }
std::uint32_t Renderer::samples_done() const { return state_->renderer->samples_done(); }
std::string Renderer::device_name() const { return state_->context->device().name; }
vk::Renderer& Renderer::backend() { return *state_->renderer; }
vk::VulkanContext& Renderer::context() { return *state_->context; }

// ---- Frames ---------------------------------------------------------------------------------

namespace {

// "x" or "x,y,z" -> a value and its component count, or 0 components when malformed.
int parse_value(std::string_view text, glm::dvec3& out) {
  int n = 0;
  const char* p = text.data();
  const char* end = text.data() + text.size();
  while (n < 3) {
    auto [next, ec] = std::from_chars(p, end, out[n]);
    if (ec != std::errc()) return 0;
    ++n;
    if (next == end) return n == 1 || n == 3 ? n : 0;
    if (*next != ',') return 0;
    p = next + 1;
  }
  return 0;
}

}  // namespace

Result<ParameterTrack> parse_parameter_track(const std::string& text) {
  const auto bad = [&] {
    return make_error("--animate '" + text + "': expected NODE.PARAM=FROM:TO, each value a number "
                      "or x,y,z (e.g. ball.radius=0.5:1 or lifted.offset=0,0,0:0,1,0)");
  };
  const std::size_t dot = text.find('.');
  const std::size_t eq = text.find('=');
  if (dot == std::string::npos || eq == std::string::npos || dot == 0 || eq < dot + 2) return bad();
  const std::string values = text.substr(eq + 1);
  const std::size_t colon = values.find(':');
  if (colon == std::string::npos) return bad();
  ParameterTrack t;
  t.node = text.substr(0, dot);
  t.param = text.substr(dot + 1, eq - dot - 1);
  const int a = parse_value(std::string_view(values).substr(0, colon), t.from);
  const int b = parse_value(std::string_view(values).substr(colon + 1), t.to);
  if (a == 0 || a != b) return bad();
  return t;
}

Status apply_tracks(Renderer& renderer, const std::vector<ParameterTrack>& tracks, int frame,
                    int first, int last) {
  const double t = last == first ? 0.0 : double(frame - first) / double(last - first);
  for (const ParameterTrack& track : tracks) {
    if (Status s = renderer.set_parameter(track.node, track.param, glm::mix(track.from, track.to, t)); !s)
      return s;
  }
  return Ok{};
}

std::string frame_path(const std::string& pattern, int frame) {
  const std::size_t hash = pattern.rfind('#');
  if (hash != std::string::npos) {
    std::size_t begin = hash;
    while (begin > 0 && pattern[begin - 1] == '#') --begin;
    char digits[32];
    std::snprintf(digits, sizeof digits, "%0*d", int(hash - begin + 1), frame);
    return pattern.substr(0, begin) + digits + pattern.substr(hash + 1);
  }
  const std::size_t slash = pattern.find_last_of('/');
  std::size_t dot = pattern.rfind('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) dot = pattern.size();
  char digits[32];
  std::snprintf(digits, sizeof digits, "-%04d", frame);
  return pattern.substr(0, dot) + digits + pattern.substr(dot);
}

}  // namespace procsdf
