// Small helpers shared by the stand-alone benchmark programs (qs_bench_render,
// qs_bench_gl): comma lists, exit-on-error unwrapping, medians.
#pragma once

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "qs/bench/median.h"
#include "qs/status.h"

namespace qs::bench::tool {

// "a,b,,c" -> {"a", "b", "c"}.
inline std::vector<std::string> splitList(const std::string& s) {
    std::vector<std::string> v;
    std::stringstream ss(s);
    for (std::string x; std::getline(ss, x, ',');)
        if (!x.empty()) v.push_back(x);
    return v;
}

// Prints "PROGRAM: WHAT: message" and exits 1 when `s` is an error.
inline void check(const char* program, const Status& s, const std::string& what) {
    if (!s) {
        std::fprintf(stderr, "%s: %s: %s\n", program, what.c_str(), s.message().c_str());
        std::exit(1);
    }
}

// The value of `e`, or the message of check() and exit 1.
template <typename T>
T check(const char* program, Expected<T> e, const std::string& what) {
    if (!e) check(program, e.status(), what);
    return std::move(e).value();
}

// check() bound to one program's name: `const bench::tool::Checker check{"qs_bench_gl"};`
// then check(status, "what") and check(expected, "what").
struct Checker {
    const char* program;
    void operator()(const Status& s, const std::string& what) const { tool::check(program, s, what); }
    template <typename T>
    T operator()(Expected<T> e, const std::string& what) const {
        return tool::check(program, std::move(e), what);
    }
};

using qs::bench::median;

}  // namespace qs::bench::tool
