# Read by scripts/llama_wheel.sh's build right after llama-cpp-python's project() call
# (CMAKE_PROJECT_llama_cpp_INCLUDE). llama-cpp-python forces the cache entry LLAMA_BUILD_COMMON on;
# a normal variable of the same name shadows it (policy CMP0126, which its minimum CMake version
# sets), so llama.cpp's `common` helper library is not compiled. The Python bindings load only
# libllama and ggml, whose machine code is the same either way; `common` was half the build.
set(LLAMA_BUILD_COMMON OFF)
