// tinyobjloader's parser, compiled from its header into the sanitizer and fuzz builds only
// (lib/CMakeLists.txt), so that AddressSanitizer, UndefinedBehaviorSanitizer and libFuzzer's
// coverage see inside the code that reads hostile OBJ files. Normal builds link Debian's
// libtinyobjloader.so, built from the same header.
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>
