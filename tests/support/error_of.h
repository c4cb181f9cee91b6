#pragma once
/// The message of the shadecheck Error that `f` throws, or "" when it throws none.
#include <functional>
#include <string>

#include "scene/error.h"

namespace shadecheck::test {

inline std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

}  // namespace shadecheck::test
