// The OpenGL 3.3 core functions the renderer uses, loaded at run time through the context's
// own loader (OSMesaGetProcAddress or glfwGetProcAddress). Nothing calls gl* symbols directly,
// so the offscreen (OSMesa) and windowed (libGL) paths can live in one executable.
#pragma once

#include <GL/glcorearb.h>

namespace objrecon::viz {

#define OBJRECON_GL_FUNCTIONS(X)                                                                 \
  X(PFNGLGETSTRINGPROC, GetString) X(PFNGLGETERRORPROC, GetError) X(PFNGLVIEWPORTPROC, Viewport) \
  X(PFNGLSCISSORPROC, Scissor) X(PFNGLCLEARCOLORPROC, ClearColor) X(PFNGLCLEARPROC, Clear)        \
  X(PFNGLENABLEPROC, Enable) X(PFNGLDISABLEPROC, Disable) X(PFNGLDEPTHFUNCPROC, DepthFunc)        \
  X(PFNGLBLENDFUNCPROC, BlendFunc) X(PFNGLCREATESHADERPROC, CreateShader)                        \
  X(PFNGLSHADERSOURCEPROC, ShaderSource) X(PFNGLCOMPILESHADERPROC, CompileShader)                \
  X(PFNGLGETSHADERIVPROC, GetShaderiv) X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)            \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram) X(PFNGLATTACHSHADERPROC, AttachShader)                \
  X(PFNGLLINKPROGRAMPROC, LinkProgram) X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                    \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog) X(PFNGLDELETESHADERPROC, DeleteShader)        \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram) X(PFNGLUSEPROGRAMPROC, UseProgram)                    \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation) X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv) \
  X(PFNGLUNIFORM1FPROC, Uniform1f) X(PFNGLUNIFORM2FPROC, Uniform2f) X(PFNGLUNIFORM1IPROC, Uniform1i) \
  X(PFNGLUNIFORM3FPROC, Uniform3f) X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                  \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray) X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays) \
  X(PFNGLGENBUFFERSPROC, GenBuffers) X(PFNGLBINDBUFFERPROC, BindBuffer)                          \
  X(PFNGLBUFFERDATAPROC, BufferData) X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                    \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                                           \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray) X(PFNGLDRAWARRAYSPROC, DrawArrays) \
  X(PFNGLGENTEXTURESPROC, GenTextures) X(PFNGLBINDTEXTUREPROC, BindTexture)                      \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D) X(PFNGLTEXPARAMETERIPROC, TexParameteri)                    \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures) X(PFNGLACTIVETEXTUREPROC, ActiveTexture)            \
  X(PFNGLPIXELSTOREIPROC, PixelStorei) X(PFNGLREADPIXELSPROC, ReadPixels) X(PFNGLFINISHPROC, Finish)

struct GlApi {
#define OBJRECON_GL_DECLARE(type, name) type name = nullptr;
  OBJRECON_GL_FUNCTIONS(OBJRECON_GL_DECLARE)
#undef OBJRECON_GL_DECLARE
};

/// Resolves a GL function by name; returns nullptr when it is missing.
using GlLoader = void* (*)(const char* name);

/// Loads every function above; throws std::runtime_error naming the first missing one.
[[nodiscard]] GlApi load_gl(GlLoader loader);

}  // namespace objrecon::viz
