#include "program.h"

#include <cstring>
#include <initializer_list>
#include <vector>

namespace sweepskin::gpu {
namespace {

std::string info_log(GLuint object, bool is_program) {
    GLint length = 0;
    is_program ? glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length)
               : glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(size_t(length > 0 ? length : 1), '\0');
    is_program ? glGetProgramInfoLog(object, length, nullptr, log.data())
               : glGetShaderInfoLog(object, length, nullptr, log.data());
    return std::string(log.data());
}

// Compiles one shader stage; 0 with the driver's log in `error`.
GLuint compile_stage(GLenum stage, const char* kind, const char* name, const char* source,
                     std::string* error) {
    const GLuint shader = glCreateShader(stage);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = GL_FALSE;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok) return shader;
    if (error)
        *error = std::string("The ") + kind + " " + name +
                 " does not compile: " + info_log(shader, false);
    glDeleteShader(shader);
    return 0;
}

// Links the shaders (deleting them: they are freed with the program they are attached to).
GLuint link(const char* kind, const char* name, std::initializer_list<GLuint> shaders,
            std::string* error) {
    const GLuint program = glCreateProgram();
    for (GLuint shader : shaders) glAttachShader(program, shader);
    glLinkProgram(program);
    for (GLuint shader : shaders) glDeleteShader(shader);
    GLint ok = GL_FALSE;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (ok) return program;
    if (error)
        *error =
            std::string("The ") + kind + " " + name + " does not link: " + info_log(program, true);
    glDeleteProgram(program);
    return 0;
}

}  // namespace

GLuint compile_compute(const char* name, const char* source, const std::string& defines,
                       std::string* error) {
    const char* body = std::strchr(source, '\n');
    const std::string text =
        body ? std::string(source, body + 1) + defines + (body + 1) : std::string(source);
    const char* text_ptr = text.c_str();
    const GLuint shader = compile_stage(GL_COMPUTE_SHADER, "compute kernel", name, text_ptr, error);
    return shader ? link("compute kernel", name, {shader}, error) : 0;
}

GLuint compile_draw(const char* name, const char* vertex_source, const char* fragment_source,
                    std::string* error) {
    const GLuint vertex =
        compile_stage(GL_VERTEX_SHADER, "vertex shader", name, vertex_source, error);
    if (!vertex) return 0;
    const GLuint fragment =
        compile_stage(GL_FRAGMENT_SHADER, "fragment shader", name, fragment_source, error);
    if (!fragment) {
        glDeleteShader(vertex);
        return 0;
    }
    return link("draw program", name, {vertex, fragment}, error);
}

}  // namespace sweepskin::gpu
