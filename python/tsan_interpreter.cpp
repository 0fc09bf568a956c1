// A Python interpreter for the tsan preset: CPython's own main, linked into an executable built
// with -fsanitize=thread. The TSan runtime must be in the main executable; Debian's python3
// cannot load it later (preloading clang's shared runtime crashes the interpreter at start-up),
// so the sanitized _shoal module is imported from here instead (docs/sanitizers.md).
#include <Python.h>

int main(int argc, char** argv) { return Py_BytesMain(argc, argv); }
