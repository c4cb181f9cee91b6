// shadecheck-gl-worker: draws exported scenes (exporters/gl/exporter.h)
// with OpenGL fixed-function lighting through Mesa's llvmpipe, headless (EGL,
// surfaceless platform, a float framebuffer object), and writes every pass as
// 32-bit floats. It is its own process so that a crash or hang in Mesa ends
// this process, never shadecheck (reference/gl.cpp runs it under the
// renderer watchdog, with a timeout and a memory limit). It links no
// shadecheck library: it reads only its input file and writes only its output.
//
//   shadecheck-gl-worker --version
//   shadecheck-gl-worker [--default-clamping] IN OUT [IN OUT ...]
//
// Several pairs are drawn in order in one context (one Mesa start-up and one
// shader compile per state for the whole batch); each OUT is written as
// OUT.part and renamed to OUT once whole, so a reader that sees OUT may read
// it while the worker goes on. On an error the worker stops at that pair
// (exit 1): the OUTs before it are whole, that one and the rest are absent.
//
// Output (docs/gl.md, "The worker"): kOutputMagic, width, height, passes,
// fog (int32 each), the GL_VERSION and GL_RENDERER strings (256 bytes each,
// NUL-padded), then per light pass W×H×3 floats, the object-id pass W×H
// floats and, with a depth cue, the view-depth pass W×H floats, rows top first; last
// the seconds spent drawing and reading back (a double).
#define GL_GLEXT_PROTOTYPES 1
#define EGL_EGLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "exporters/gl/wire.h"

namespace {

using shadecheck::exporters::gl::kInputMagic;
using shadecheck::exporters::gl::kLightsPerPass;
using shadecheck::exporters::gl::kOutputMagic;

struct Fail : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Reads the input file field by field; every read is bounds-checked.
class Reader {
  public:
    explicit Reader(std::string bytes) : m_bytes(std::move(bytes)) {}
    void raw(void* out, std::size_t n) {
        if (m_pos + n > m_bytes.size() || m_pos + n < m_pos)
            throw Fail("input: truncated at byte " + std::to_string(m_pos));
        std::memcpy(out, m_bytes.data() + m_pos, n);
        m_pos += n;
    }
    std::int32_t i32(std::int32_t lo, std::int32_t hi, const char* what) {
        std::int32_t v;
        raw(&v, 4);
        if (v < lo || v > hi)
            throw Fail(std::string("input: ") + what + " = " + std::to_string(v) +
                       " is out of range");
        return v;
    }
    void floats(float* out, std::size_t n) { raw(out, 4 * n); }
    bool done() const { return m_pos == m_bytes.size(); }

  private:
    std::string m_bytes;
    std::size_t m_pos = 0;
};

struct Light {
    float position[4], color[3], attenuation[3];
};
struct Batch {
    std::int32_t first, count, flat;
    float ambient[3], diffuse[3], specular[3], shininess, id;
};
struct Input {
    int width = 0, height = 0;
    bool ortho = false;
    float projection[16], global_ambient[3];
    std::vector<Light> lights;
    bool fog = false;
    float fog_start = 0, fog_end = 1;
    std::vector<Batch> batches;
    std::vector<float> positions, normals;
    std::vector<float> view_depth;  ///< (−z_e, 0, 0) per vertex: the depth pass's colours
};

Input read_input(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Fail("cannot open " + path);
    Reader r(std::string(std::istreambuf_iterator<char>(f), {}));
    char magic[8];
    r.raw(magic, 8);
    if (std::memcmp(magic, kInputMagic, 8) != 0) throw Fail("input: not a shadecheck GL file");
    Input in;
    in.width = r.i32(1, 8192, "width");
    in.height = r.i32(1, 8192, "height");
    in.ortho = r.i32(0, 1, "orthographic") != 0;
    r.floats(in.projection, 16);
    r.floats(in.global_ambient, 3);
    in.lights.resize(std::size_t(r.i32(0, 1 << 20, "lights")));
    for (Light& l : in.lights) {
        r.floats(l.position, 4);
        r.floats(l.color, 3);
        r.floats(l.attenuation, 3);
    }
    in.fog = r.i32(0, 1, "fog") != 0;
    r.floats(&in.fog_start, 1);
    r.floats(&in.fog_end, 1);
    in.batches.resize(std::size_t(r.i32(0, 1 << 28, "batches")));
    for (Batch& b : in.batches) {
        b.first = r.i32(0, INT32_MAX, "batch first");
        b.count = r.i32(0, INT32_MAX, "batch count");
        b.flat = r.i32(0, 1, "batch flat");
        r.floats(b.ambient, 3);
        r.floats(b.diffuse, 3);
        r.floats(b.specular, 3);
        r.floats(&b.shininess, 1);
        r.floats(&b.id, 1);
    }
    const auto vertices = std::size_t(r.i32(0, INT32_MAX / 3, "vertices"));
    for (const Batch& b : in.batches)
        if (std::size_t(b.first) + std::size_t(b.count) > vertices)
            throw Fail("input: a batch reaches past the vertices");
    in.positions.resize(3 * vertices);
    in.normals.resize(3 * vertices);
    r.floats(in.positions.data(), in.positions.size());
    r.floats(in.normals.data(), in.normals.size());
    if (!r.done()) throw Fail("input: bytes after the vertices");
    in.view_depth.assign(3 * vertices, 0.f);
    for (std::size_t v = 0; v < vertices; ++v) in.view_depth[3 * v] = -in.positions[3 * v + 2];
    return in;
}

/// A current GL compatibility context on EGL's surfaceless platform.
void make_context() {
    const char* exts = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!exts || !std::strstr(exts, "EGL_MESA_platform_surfaceless"))
        throw Fail("EGL has no EGL_MESA_platform_surfaceless (install libegl-mesa0)");
    EGLDisplay d =
        eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (d == EGL_NO_DISPLAY || !eglInitialize(d, &major, &minor))
        throw Fail("eglInitialize failed on the surfaceless platform");
    if (!eglBindAPI(EGL_OPENGL_API)) throw Fail("eglBindAPI(EGL_OPENGL_API) failed");
    const EGLint attrs[] = {EGL_CONTEXT_MAJOR_VERSION,
                            4,
                            EGL_CONTEXT_MINOR_VERSION,
                            5,
                            EGL_CONTEXT_OPENGL_PROFILE_MASK,
                            EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT,
                            EGL_NONE};
    EGLContext c = eglCreateContext(d, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attrs);
    if (c == EGL_NO_CONTEXT) throw Fail("no OpenGL 4.5 compatibility context");
    if (!eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, c)) throw Fail("eglMakeCurrent failed");
}

std::string gl_string(GLenum name) {
    const auto* s = reinterpret_cast<const char*>(glGetString(name));
    return s ? s : "";
}

void check_gl(const char* what) {
    if (const GLenum e = glGetError(); e != GL_NO_ERROR) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "%s: GL error 0x%x", what, e);
        throw Fail(buf);
    }
}

/// A W×H GL_RGBA32F colour buffer and a 32-bit float depth buffer, bound.
struct Framebuffer {
    GLuint fb = 0, rb[2] = {0, 0};
    Framebuffer() = default;
    Framebuffer(const Framebuffer&) = delete;
    Framebuffer& operator=(const Framebuffer&) = delete;
    ~Framebuffer() {
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        if (rb[0] || rb[1]) glDeleteRenderbuffers(2, rb);
        if (fb) glDeleteFramebuffers(1, &fb);
    }
};

void make_framebuffer(int w, int h, Framebuffer& target) {
    GLuint& fb = target.fb;
    GLuint* rb = target.rb;
    glGenFramebuffers(1, &fb);
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    glGenRenderbuffers(2, rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb[0]);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, w, h);
    glBindRenderbuffer(GL_RENDERBUFFER, rb[1]);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw Fail("the float framebuffer is incomplete");
    glDrawBuffer(GL_COLOR_ATTACHMENT0);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    check_gl("framebuffer");
}

void set_state(const Input& in, bool default_clamping) {
    glViewport(0, 0, in.width, in.height);
    glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);  // the reversed depth of the projection
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixf(in.projection);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();  // positions, normals and lights are already in eye space
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_GREATER);
    glClearDepth(0.0);
    glDisable(GL_CULL_FACE);
    glDisable(GL_DITHER);
    glDisable(GL_MULTISAMPLE);
    glDisable(GL_NORMALIZE);
    if (!default_clamping) {
        // The compatibility profile clamps vertex colours to [0, 1] by default
        // (GL_CLAMP_VERTEX_COLOR is GL_TRUE; tests/gl pin it): off, and so are
        // the fragment and read-back clamps.
        glClampColor(GL_CLAMP_VERTEX_COLOR, GL_FALSE);
        glClampColor(GL_CLAMP_FRAGMENT_COLOR, GL_FALSE);
        glClampColor(GL_CLAMP_READ_COLOR, GL_FALSE);
    }
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
    glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, in.ortho ? GL_FALSE : GL_TRUE);
    glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, GL_SINGLE_COLOR);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, in.positions.data());
    glNormalPointer(GL_FLOAT, 0, in.normals.data());
    check_gl("state");
}

const float kZero[4] = {0, 0, 0, 1};

void set_material(const Batch& b) {
    const float a[4] = {b.ambient[0], b.ambient[1], b.ambient[2], 1};
    const float d[4] = {b.diffuse[0], b.diffuse[1], b.diffuse[2], 1};
    const float s[4] = {b.specular[0], b.specular[1], b.specular[2], 1};
    glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT, a);
    glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, d);
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, s);
    glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, kZero);
    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, b.shininess);
}

/// Light pass p: lights [8p, 8p + 8), the global ambient term in pass 0 only.
void set_lights(const Input& in, int pass) {
    glEnable(GL_LIGHTING);
    const float amb[4] = {in.global_ambient[0], in.global_ambient[1], in.global_ambient[2], 1};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, pass == 0 ? amb : kZero);
    for (int k = 0; k < kLightsPerPass; ++k) {
        const std::size_t l = std::size_t(pass) * kLightsPerPass + std::size_t(k);
        const GLenum id = GLenum(GL_LIGHT0 + k);
        if (l >= in.lights.size()) {
            glDisable(id);
            continue;
        }
        const Light& L = in.lights[l];
        const float c[4] = {L.color[0], L.color[1], L.color[2], 1};
        glEnable(id);
        glLightfv(id, GL_POSITION, L.position);  // modelview = identity: eye space as given
        glLightfv(id, GL_AMBIENT, kZero);
        glLightfv(id, GL_DIFFUSE, c);
        glLightfv(id, GL_SPECULAR, c);
        glLightf(id, GL_CONSTANT_ATTENUATION, L.attenuation[0]);
        glLightf(id, GL_LINEAR_ATTENUATION, L.attenuation[1]);
        glLightf(id, GL_QUADRATIC_ATTENUATION, L.attenuation[2]);
        glLightf(id, GL_SPOT_CUTOFF, 180.f);
    }
    check_gl("lights");
}

enum class Pass { light, id, depth };

/// Draws every batch; returns the colour buffer, rows top first (GL's row 0
/// is the bottom one), `channels` of RGBA per pixel.
std::vector<float> draw(const Input& in, Pass pass, int channels) {
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDisable(GL_FOG);
    if (pass == Pass::depth) {
        // Each vertex's colour is its view depth −z_e: GL interpolates it
        // perspective-correctly, so the buffer holds the exact view depth of
        // each pixel's point, from which reference/gl.cpp computes GL's linear
        // fog factor. (GL's own fog unit is not used: llvmpipe gives a wrong
        // fog coordinate across triangles clipped at the near plane, with
        // GL_FRAGMENT_DEPTH and GL_FOG_COORD alike; measured on
        // depth-cue-outside-range, whose floor reaches behind the eye.)
        glEnableClientState(GL_COLOR_ARRAY);
        glColorPointer(3, GL_FLOAT, 0, in.view_depth.data());
    } else {
        glDisableClientState(GL_COLOR_ARRAY);
    }
    for (const Batch& b : in.batches) {
        if (b.count == 0) continue;
        // Only the light passes' colours are flat; the id and fog passes' are
        // constant per batch anyway (and flat shading must not touch the fog).
        glShadeModel(b.flat && pass == Pass::light ? GL_FLAT : GL_SMOOTH);
        if (pass == Pass::light) set_material(b);
        if (pass == Pass::id) glColor4f(b.id, 0, 0, 1);
        glDrawArrays(GL_TRIANGLES, b.first, b.count);
    }
    glFinish();
    check_gl("draw");
    const std::size_t w = std::size_t(in.width), h = std::size_t(in.height);
    std::vector<float> rgba(4 * w * h);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, in.width, in.height, GL_RGBA, GL_FLOAT, rgba.data());
    check_gl("glReadPixels");
    std::vector<float> out(std::size_t(channels) * w * h);
    for (std::size_t y = 0; y < h; ++y)
        for (std::size_t x = 0; x < w; ++x)
            for (std::size_t c = 0; c < std::size_t(channels); ++c)
                out[std::size_t(channels) * ((h - 1 - y) * w + x) + c] = rgba[4 * (y * w + x) + c];
    return out;
}

void put_string(std::ofstream& f, const std::string& s) {
    char buf[256] = {};
    std::memcpy(buf, s.data(), std::min(s.size(), sizeof buf - 1));
    f.write(buf, sizeof buf);
}

/// Draws the scene in `in_path` and writes its passes to `out_path` (as
/// OUT.part, renamed once whole). The state every draw depends on is set
/// here for each scene, so a scene's output is the same whatever came before.
void draw_scene(const std::string& in_path, const std::string& out_path, bool default_clamping,
                const std::string& version, const std::string& renderer) {
    const Input in = read_input(in_path);
    Framebuffer framebuffer;
    make_framebuffer(in.width, in.height, framebuffer);
    set_state(in, default_clamping);
    const int passes = std::max(1, int((in.lights.size() + kLightsPerPass - 1) / kLightsPerPass));
    const std::string part = out_path + ".part";
    std::ofstream f(part, std::ios::binary | std::ios::trunc);
    if (!f) throw Fail("cannot write " + part);
    f.write(kOutputMagic, 8);
    const std::int32_t header[4] = {in.width, in.height, passes, in.fog ? 1 : 0};
    f.write(reinterpret_cast<const char*>(header), sizeof header);
    put_string(f, version);
    put_string(f, renderer);
    const auto write = [&](const std::vector<float>& v) {
        f.write(reinterpret_cast<const char*>(v.data()), std::streamsize(4 * v.size()));
    };
    const auto t0 = std::chrono::steady_clock::now();
    for (int p = 0; p < passes; ++p) {
        set_lights(in, p);
        write(draw(in, Pass::light, 3));
    }
    glDisable(GL_LIGHTING);
    write(draw(in, Pass::id, 1));
    if (in.fog) write(draw(in, Pass::depth, 1));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    f.write(reinterpret_cast<const char*>(&seconds), sizeof seconds);
    f.close();
    if (!f) throw Fail("cannot write " + part);
    if (std::rename(part.c_str(), out_path.c_str()) != 0)
        throw Fail("cannot rename " + part + " to " + out_path + ": " + std::strerror(errno));
}

int run(int argc, char** argv) {
    bool default_clamping = false;
    std::vector<std::string> args;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        if (a == "--default-clamping")
            default_clamping = true;
        else
            args.push_back(a);
    }
    if (args.size() == 1 && args[0] == "--version") {
        make_context();
        std::printf("%s\n%s\n", gl_string(GL_VERSION).c_str(), gl_string(GL_RENDERER).c_str());
        return 0;
    }
    if (args.empty() || args.size() % 2 != 0)
        throw Fail("usage: shadecheck-gl-worker [--default-clamping] IN OUT [IN OUT ...]");
    make_context();
    const std::string version = gl_string(GL_VERSION), renderer = gl_string(GL_RENDERER);
    for (std::size_t k = 0; k < args.size(); k += 2) try {
            draw_scene(args[k], args[k + 1], default_clamping, version, renderer);
        } catch (const std::exception& e) {
            throw Fail(args[k] + ": " + e.what());
        }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "shadecheck-gl-worker: %s\n", e.what());
        return 1;
    }
}
