// tinyobjloader's implementation, compiled into the fuzz build so that the
// sanitizers and coverage see it (the main build links Debian's library).
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>
