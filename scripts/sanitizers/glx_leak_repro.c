/* Reproduction of the only LeakSanitizer report of viz_view_xvfb_smoke, with nothing of objrecon
   (see tests/viz/keep_dri_loaded.cpp). A GLFW window with the viewer's 3.3 core context, one
   shader program, one VAO/VBO draw and a glReadPixels; everything deleted, window destroyed,
   glfwTerminate. Not built by CMake:
     gcc -fsanitize=address -fno-omit-frame-pointer -g scripts/sanitizers/glx_leak_repro.c \
         -o /tmp/glx_leak_repro -l:libglfw.so.3 -lGL
     xvfb-run -a -s "-screen 0 1600x900x24" /tmp/glx_leak_repro 1   # 112 bytes in 2 blocks
     xvfb-run -a -s "-screen 0 1600x900x24" /tmp/glx_leak_repro 0   # no shader program: clean
   With build-asan/tests/viz/libobjrecon_test_keep_dri_loaded.so preloaded after libasan.so, the
   first run is clean too. */
#define GL_GLEXT_PROTOTYPES 0
#include <GLFW/glfw3.h>
#include <GL/glext.h>
#include <stdio.h>
#include <stdlib.h>
#define P(t, n) t n = (t)glfwGetProcAddress(#n)
int main(int argc, char** argv) {
  int shaders = argc > 1 ? atoi(argv[1]) : 1;
  if (!glfwInit()) { fprintf(stderr, "glfwInit failed\n"); return 1; }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  GLFWwindow* w = glfwCreateWindow(800, 450, "min", NULL, NULL);
  if (!w) { fprintf(stderr, "no window\n"); glfwTerminate(); return 1; }
  glfwMakeContextCurrent(w);
  glfwSwapInterval(0);
  if (shaders) {
    P(PFNGLCREATESHADERPROC, glCreateShader); P(PFNGLSHADERSOURCEPROC, glShaderSource);
    P(PFNGLCOMPILESHADERPROC, glCompileShader); P(PFNGLCREATEPROGRAMPROC, glCreateProgram);
    P(PFNGLATTACHSHADERPROC, glAttachShader); P(PFNGLLINKPROGRAMPROC, glLinkProgram);
    P(PFNGLUSEPROGRAMPROC, glUseProgram); P(PFNGLDELETESHADERPROC, glDeleteShader);
    P(PFNGLDELETEPROGRAMPROC, glDeleteProgram); P(PFNGLGENVERTEXARRAYSPROC, glGenVertexArrays);
    P(PFNGLBINDVERTEXARRAYPROC, glBindVertexArray); P(PFNGLDELETEVERTEXARRAYSPROC, glDeleteVertexArrays);
    P(PFNGLGENBUFFERSPROC, glGenBuffers); P(PFNGLBINDBUFFERPROC, glBindBuffer);
    P(PFNGLBUFFERDATAPROC, glBufferData); P(PFNGLDELETEBUFFERSPROC, glDeleteBuffers);
    P(PFNGLVERTEXATTRIBPOINTERPROC, glVertexAttribPointer);
    P(PFNGLENABLEVERTEXATTRIBARRAYPROC, glEnableVertexAttribArray);
    const char* vs = "#version 330 core\nlayout(location=0) in vec3 p; void main(){gl_Position=vec4(p,1);}";
    const char* fs = "#version 330 core\nout vec4 c; void main(){c=vec4(1,0,0,1);}";
    GLuint v = glCreateShader(GL_VERTEX_SHADER), f = glCreateShader(GL_FRAGMENT_SHADER);
    glShaderSource(v, 1, &vs, NULL); glCompileShader(v);
    glShaderSource(f, 1, &fs, NULL); glCompileShader(f);
    GLuint prog = glCreateProgram(); glAttachShader(prog, v); glAttachShader(prog, f); glLinkProgram(prog);
    GLuint vao, vbo; glGenVertexArrays(1, &vao); glBindVertexArray(vao);
    float tri[9] = {-1, -1, 0, 1, -1, 0, 0, 1, 0};
    glGenBuffers(1, &vbo); glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, sizeof tri, tri, GL_STATIC_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, 0); glEnableVertexAttribArray(0);
    for (int i = 0; i < 3; ++i) {
      glClear(GL_COLOR_BUFFER_BIT); glUseProgram(prog); glDrawArrays(GL_TRIANGLES, 0, 3);
      glfwSwapBuffers(w); glfwPollEvents();
    }
    static unsigned char px[800 * 450 * 4];
    glReadPixels(0, 0, 800, 450, GL_RGBA, GL_UNSIGNED_BYTE, px);
    glDeleteBuffers(1, &vbo); glDeleteVertexArrays(1, &vao);
    glDeleteProgram(prog); glDeleteShader(v); glDeleteShader(f);
  } else {
    for (int i = 0; i < 3; ++i) { glfwSwapBuffers(w); glfwPollEvents(); }
  }
  glfwMakeContextCurrent(NULL);
  glfwDestroyWindow(w);
  glfwTerminate();
  return 0;
}
