#include "objrecon/viz/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "objrecon/viz/font.hpp"

namespace objrecon::viz {

namespace {

constexpr const char* kVs3d = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec4 tcol;
layout(location = 2) in vec4 icol;
uniform mat4 mvp;
uniform int mode;        // 0 true colour, 1 instance colour, 2 fixed colour
uniform vec3 fixed_col;
uniform float size_k;    // splat size in px at w = 1
out vec3 col;
void main() {
  gl_Position = mvp * vec4(pos, 1.0);
  gl_PointSize = clamp(size_k / max(gl_Position.w, 1e-3), 1.0, 24.0);
  col = mode == 0 ? tcol.rgb : (mode == 1 ? icol.rgb : fixed_col);
}
)";
constexpr const char* kFs3d = R"(#version 330 core
in vec3 col;
out vec4 frag;
void main() { frag = vec4(col, 1.0); }
)";
constexpr const char* kVs2d = R"(#version 330 core
layout(location = 0) in vec2 px;
layout(location = 1) in vec4 rgba;
layout(location = 2) in vec2 uv;
uniform vec2 fb;
out vec4 c;
out vec2 t;
void main() {
  gl_Position = vec4(2.0 * px.x / fb.x - 1.0, 1.0 - 2.0 * px.y / fb.y, 0.0, 1.0);
  c = rgba;
  t = uv;
}
)";
constexpr const char* kFs2d = R"(#version 330 core
in vec4 c;
in vec2 t;
uniform sampler2D img;
out vec4 frag;
void main() { frag = t.x < 0.0 ? c : vec4(texture(img, t).rgb, 1.0); }
)";

struct Vertex3d {
  float x, y, z;
  std::uint8_t t[4];
  std::uint8_t i[4];
};
struct Vertex2d {
  float x, y;
  float r, g, b, a;
  float u, v;
};

const Rgb8 kBackground{28, 30, 36};

unsigned compile(const GlApi& gl, GLenum type, const char* src) {
  const GLuint s = gl.CreateShader(type);
  gl.ShaderSource(s, 1, &src, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
    gl.DeleteShader(s);
    throw std::runtime_error(std::string("viz: shader does not compile: ") + log);
  }
  return s;
}

unsigned link(const GlApi& gl, const char* vs, const char* fs) {
  const GLuint v = compile(gl, GL_VERTEX_SHADER, vs), f = compile(gl, GL_FRAGMENT_SHADER, fs);
  const GLuint p = gl.CreateProgram();
  gl.AttachShader(p, v);
  gl.AttachShader(p, f);
  gl.LinkProgram(p);
  gl.DeleteShader(v);
  gl.DeleteShader(f);
  GLint ok = 0;
  gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
    gl.DeleteProgram(p);
    throw std::runtime_error(std::string("viz: shader program does not link: ") + log);
  }
  return p;
}

void push_rect(std::vector<Vertex2d>& out, float x0, float y0, float x1, float y1, Rgb8 c, float a,
               bool textured = false) {
  const float r = c.r / 255.0f, g = c.g / 255.0f, b = c.b / 255.0f;
  auto v = [&](float x, float y, float u, float w) {
    out.push_back({x, y, r, g, b, a, textured ? u : -1.0f, textured ? w : -1.0f});
  };
  v(x0, y0, 0, 0); v(x1, y0, 1, 0); v(x1, y1, 1, 1);
  v(x0, y0, 0, 0); v(x1, y1, 1, 1); v(x0, y1, 0, 1);
}

void push_text(std::vector<Vertex2d>& out, float x, float y, const std::string& s, int scale, Rgb8 c) {
  const auto k = static_cast<float>(scale);
  for (const auto& p : text_pixels(s)) {
    const auto px = static_cast<float>(p.x), py = static_cast<float>(p.y);
    push_rect(out, x + px * k, y + py * k, x + (px + 1) * k, y + (py + 1) * k, c, 1.0f);
  }
}

}  // namespace

ColorMode parse_color_mode(const std::string& s) {
  if (s == "true") return ColorMode::True;
  if (s == "instance") return ColorMode::Instance;
  throw std::invalid_argument("unknown colour mode '" + s + "' (expected true or instance)");
}

void DrawOptions::validate() const {
  if (!(point_size_m > 0) || !std::isfinite(point_size_m))
    throw std::invalid_argument("viz: point_size_m must be finite and > 0");
  if (!(camera.distance > 0) || !(camera.fov_y_deg > 1 && camera.fov_y_deg < 179))
    throw std::invalid_argument("viz: camera distance must be > 0 and fov within (1, 179) deg");
}

Rgb8 instance_color(std::uint16_t id) {
  static constexpr Rgb8 kPalette[] = {{230, 25, 75},  {60, 180, 75},   {255, 225, 25}, {0, 130, 200},
                                      {245, 130, 48}, {145, 30, 180},  {70, 240, 240}, {240, 50, 230},
                                      {210, 245, 60}, {250, 190, 212}, {0, 128, 128},  {220, 190, 255},
                                      {170, 110, 40}, {255, 250, 200}, {128, 0, 0},    {170, 255, 195}};
  return id == 0 ? Rgb8{128, 128, 128} : kPalette[(id - 1) % 16];
}

ColorImage posterize(const ColorImage& image, int bits) {
  if (bits < 1 || bits > 8) throw std::invalid_argument("posterize: bits must be within [1, 8]");
  if (bits == 8) return image;
  const int shift = 8 - bits;
  auto q = [shift](std::uint8_t v) { return static_cast<std::uint8_t>(((v >> shift) << shift) | (1 << (shift - 1))); };
  ColorImage out = image;
  for (auto& p : out.data) p = Rgb8{q(p.r), q(p.g), q(p.b)};
  return out;
}

Layout layout_for(int image_width, int image_height, bool show_image, int width, int height) {
  Layout l;
  l.height = height;
  l.view_w = width;
  if (!show_image || image_width <= 0 || image_height <= 0 || width < 2) return l;
  const int half = width / 2;
  const double s = std::min(static_cast<double>(half) / image_width, static_cast<double>(height) / image_height);
  l.image_w = std::max(1, static_cast<int>(std::lround(image_width * s)));
  l.image_h = std::max(1, static_cast<int>(std::lround(image_height * s)));
  l.image_x = (half - l.image_w) / 2;
  l.image_y = (height - l.image_h) / 2;
  l.view_x = half;
  l.view_w = width - half;
  return l;
}

Renderer::Renderer(const GlApi& gl) : gl_(gl) {
  prog3d_ = link(gl_, kVs3d, kFs3d);
  prog2d_ = link(gl_, kVs2d, kFs2d);
  GLuint ids[2];
  gl_.GenVertexArrays(2, ids);
  vao3d_ = ids[0];
  vao2d_ = ids[1];
  gl_.GenBuffers(2, ids);
  vbo3d_ = ids[0];
  vbo2d_ = ids[1];
  GLuint t = 0;
  gl_.GenTextures(1, &t);
  tex_ = t;

  gl_.BindVertexArray(vao3d_);
  gl_.BindBuffer(GL_ARRAY_BUFFER, vbo3d_);
  gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex3d), nullptr);
  gl_.VertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(Vertex3d),
                          reinterpret_cast<void*>(offsetof(Vertex3d, t)));
  gl_.VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(Vertex3d),
                          reinterpret_cast<void*>(offsetof(Vertex3d, i)));
  for (GLuint a = 0; a < 3; ++a) gl_.EnableVertexAttribArray(a);

  gl_.BindVertexArray(vao2d_);
  gl_.BindBuffer(GL_ARRAY_BUFFER, vbo2d_);
  gl_.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex2d), nullptr);
  gl_.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(Vertex2d), reinterpret_cast<void*>(offsetof(Vertex2d, r)));
  gl_.VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex2d), reinterpret_cast<void*>(offsetof(Vertex2d, u)));
  for (GLuint a = 0; a < 3; ++a) gl_.EnableVertexAttribArray(a);
  gl_.BindVertexArray(0);
}

Renderer::~Renderer() {
  GLuint v[2] = {vao3d_, vao2d_}, b[2] = {vbo3d_, vbo2d_}, t = tex_;
  gl_.DeleteVertexArrays(2, v);
  gl_.DeleteBuffers(2, b);
  gl_.DeleteTextures(1, &t);
  gl_.DeleteProgram(prog3d_);
  gl_.DeleteProgram(prog2d_);
}

void Renderer::set_scene(const VizScene& scene) {
  std::vector<Vertex3d> v;
  auto add = [&](const std::vector<ObjectPoint>& pts, Range& r) {
    r.first = static_cast<int>(v.size());
    for (const auto& p : pts) {
      const Eigen::Vector3f w = to_world(p.p);
      const Rgb8 ic = instance_color(p.instance);
      v.push_back({w.x(), w.y(), w.z(), {p.color.r, p.color.g, p.color.b, 255}, {ic.r, ic.g, ic.b, 255}});
    }
    r.count = static_cast<int>(v.size()) - r.first;
  };
  std::vector<ObjectPoint> raw, kept, dropped;
  for (const auto& o : scene.objects) {
    raw.insert(raw.end(), o.raw.begin(), o.raw.end());
    kept.insert(kept.end(), o.kept.begin(), o.kept.end());
    dropped.insert(dropped.end(), o.dropped.begin(), o.dropped.end());
  }
  add(raw, raw_);
  add(kept, kept_);
  add(dropped, dropped_);
  lines_.first = static_cast<int>(v.size());
  for (const auto& l : scene.lines)
    for (const Eigen::Vector3f& p : {l.a, l.b}) {
      const Eigen::Vector3f w = to_world(p);
      v.push_back({w.x(), w.y(), w.z(), {l.color.r, l.color.g, l.color.b, 255}, {l.color.r, l.color.g, l.color.b, 255}});
    }
  lines_.count = static_cast<int>(v.size()) - lines_.first;
  gl_.BindBuffer(GL_ARRAY_BUFFER, vbo3d_);
  gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(Vertex3d)), v.data(), GL_STATIC_DRAW);

  if (!scene.image.empty()) {
    const ColorImage shown = masks_over_image(scene);  // the image-space masks beside the 3D view
    gl_.BindTexture(GL_TEXTURE_2D, tex_);
    gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, shown.width, shown.height, 0, GL_RGB, GL_UNSIGNED_BYTE,
                   shown.data.data());
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  // Keep what the 2D pass needs; the points live on the GPU now.
  image_w_ = scene.image.width;
  image_h_ = scene.image.height;
  labels_.clear();
  for (const auto& o : scene.objects)
    if (!o.kept.empty()) labels_.push_back({o.id, o.label, o.centroid});
}

void Renderer::draw(const DrawOptions& o, int width, int height) {
  o.validate();
  if (width <= 0 || height <= 0) throw std::invalid_argument("viz: framebuffer size must be positive");
  const Layout L = layout_for(image_w_, image_h_, o.show_image, width, height);
  gl_.Viewport(0, 0, width, height);
  gl_.Disable(GL_SCISSOR_TEST);
  gl_.ClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  // 3D view.
  gl_.Enable(GL_SCISSOR_TEST);
  gl_.Scissor(L.view_x, 0, L.view_w, height);
  gl_.Viewport(L.view_x, 0, L.view_w, height);
  gl_.ClearColor(kBackground.r / 255.0f, kBackground.g / 255.0f, kBackground.b / 255.0f, 1.0f);
  gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl_.Disable(GL_SCISSOR_TEST);
  const float aspect = static_cast<float>(L.view_w) / static_cast<float>(height);
  const float znear = std::max(0.01f, o.camera.distance * 0.05f);
  const Eigen::Matrix4f mvp = perspective(o.camera.fov_y_deg, aspect, znear, o.camera.distance * 20 + 10) *
                              o.camera.view();
  gl_.Enable(GL_DEPTH_TEST);
  gl_.DepthFunc(GL_LEQUAL);
  gl_.Enable(GL_PROGRAM_POINT_SIZE);
  gl_.UseProgram(prog3d_);
  gl_.UniformMatrix4fv(gl_.GetUniformLocation(prog3d_, "mvp"), 1, GL_FALSE, mvp.data());
  const float f = 1.0f / std::tan(o.camera.fov_y_deg * 3.14159265f / 360.0f);
  gl_.Uniform1f(gl_.GetUniformLocation(prog3d_, "size_k"), o.point_size_m * f * static_cast<float>(height) / 2);
  const GLint mode = gl_.GetUniformLocation(prog3d_, "mode");
  gl_.Uniform1i(mode, o.colors == ColorMode::True ? 0 : 1);
  gl_.BindVertexArray(vao3d_);
  auto points = [&](const Range& r) {
    if (r.count > 0) gl_.DrawArrays(GL_POINTS, r.first, r.count);
  };
  if (o.layers.raw) points(raw_);
  if (o.layers.vjtr || o.layers.bcc) points(kept_);
  if (o.layers.vjtr) points(dropped_);
  if (lines_.count > 0) {  // camera path and frustum: their own colour in every colour mode
    gl_.Uniform1i(mode, 0);
    gl_.DrawArrays(GL_LINES, lines_.first, lines_.count);
    gl_.Uniform1i(mode, o.colors == ColorMode::True ? 0 : 1);
  }
  if (o.layers.dropped_red) {
    gl_.Uniform1i(mode, 2);
    gl_.Uniform3f(gl_.GetUniformLocation(prog3d_, "fixed_col"), 1.0f, 0.1f, 0.1f);
    points(dropped_);
  }
  gl_.Disable(GL_DEPTH_TEST);

  // 2D pass: image, labels, overlay.
  std::vector<Vertex2d> q;
  const bool textured = L.image_w > 0;
  if (textured)
    push_rect(q, static_cast<float>(L.image_x), static_cast<float>(L.image_y), static_cast<float>(L.image_x + L.image_w),
              static_cast<float>(L.image_y + L.image_h), Rgb8{}, 1.0f, true);
  const int scale = height >= 600 ? 2 : 1;
  if (o.labels) {
    for (const auto& ob : labels_) {
      const Eigen::Vector3f w = to_world(ob.centroid);
      const Eigen::Vector4f c = mvp * Eigen::Vector4f(w.x(), w.y(), w.z(), 1.0f);
      if (c.w() <= 1e-4f) continue;
      const float sx = static_cast<float>(L.view_x) + (c.x() / c.w() + 1) * 0.5f * static_cast<float>(L.view_w);
      const float sy = (1 - c.y() / c.w()) * 0.5f * static_cast<float>(height);
      const float tw = static_cast<float>(text_width(ob.text, scale)), th = static_cast<float>(text_height(scale));
      const float x0 = std::round(sx - tw / 2), y0 = std::round(sy - th / 2);
      const float pad = 2.0f * static_cast<float>(scale);
      push_rect(q, x0 - pad - th, y0 - pad, x0 + tw + pad, y0 + th + pad, Rgb8{0, 0, 0}, 0.65f);
      push_rect(q, x0 - th, y0, x0 - pad, y0 + th, instance_color(ob.id), 1.0f);
      push_text(q, x0, y0, ob.text, scale, Rgb8{255, 255, 255});
    }
  }
  float y = 6.0f * static_cast<float>(scale);
  for (const auto& line : o.overlay) {
    push_text(q, static_cast<float>(L.view_x) + 6.0f * static_cast<float>(scale), y, line, scale, Rgb8{235, 235, 170});
    y += static_cast<float>(text_height(scale) + 4 * scale);
  }
  if (q.empty()) return;
  gl_.Viewport(0, 0, width, height);
  gl_.Enable(GL_BLEND);
  gl_.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  gl_.UseProgram(prog2d_);
  gl_.Uniform2f(gl_.GetUniformLocation(prog2d_, "fb"), static_cast<float>(width), static_cast<float>(height));
  gl_.Uniform1i(gl_.GetUniformLocation(prog2d_, "img"), 0);
  gl_.ActiveTexture(GL_TEXTURE0);
  gl_.BindTexture(GL_TEXTURE_2D, tex_);
  gl_.BindVertexArray(vao2d_);
  gl_.BindBuffer(GL_ARRAY_BUFFER, vbo2d_);
  gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(q.size() * sizeof(Vertex2d)), q.data(), GL_STREAM_DRAW);
  gl_.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(q.size()));
  gl_.Disable(GL_BLEND);
  gl_.BindVertexArray(0);
}

}  // namespace objrecon::viz
