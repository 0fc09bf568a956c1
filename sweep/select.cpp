#include "sweep/select.h"

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;

struct Filter {
  std::string text;  // as the user wrote it, for messages
  std::string key;
  json value;                    // parameter filters
  std::uint64_t lo = 0, hi = 0;  // seed filters
};

[[noreturn]] void fail(const std::string& text, const std::string& what) {
  throw ConfigError("sweep --only '" + text + "': " + what);
}

std::uint64_t parse_seed(const std::string& text, const std::string& s) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 19)
    fail(text, "seed '" + s + "' must be a non-negative integer");
  return std::stoull(s);
}

Filter parse_filter(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    fail(text, "expected KEY=VALUE (e.g. seed=1-5, preset=symbolic,sync, expert={})");
  Filter f{text, text.substr(0, eq), json(), 0, 0};
  const std::string v = text.substr(eq + 1);
  if (f.key == "seed") {
    const auto dash = v.find('-');
    f.lo = parse_seed(text, v.substr(0, dash));
    f.hi = dash == std::string::npos ? f.lo : parse_seed(text, v.substr(dash + 1));
    if (f.hi < f.lo) fail(text, "seed range " + v + " is empty");
    return f;
  }
  f.value = json::parse(v, nullptr, /*allow_exceptions=*/false);
  if (f.value.is_discarded()) f.value = v;
  return f;
}

// The parameter at a dotted path, or null when a step is missing.
json at_path(const json& params, const std::string& path) {
  const json* p = &params;
  std::size_t start = 0;
  for (;;) {
    const auto dot = path.find('.', start);
    const std::string step = path.substr(start, dot - start);
    if (!p->is_object() || !p->contains(step)) return nullptr;
    p = &(*p)[step];
    if (dot == std::string::npos) return *p;
    start = dot + 1;
  }
}

bool matches(const Filter& f, const SweepRun& r) {
  if (f.key == "seed") return r.seed >= f.lo && r.seed <= f.hi;
  return at_path(r.params, f.key) == f.value;
}

}  // namespace

std::vector<SweepRun> select_runs(const std::vector<SweepRun>& runs,
                                  const std::vector<std::string>& only) {
  if (only.empty()) return runs;
  std::map<std::string, std::vector<Filter>> by_key;
  for (const auto& text : only) {
    Filter f = parse_filter(text);
    // A filter that matches nothing on its own is a typo, not an empty request.
    bool any = false;
    for (const auto& r : runs) any = any || matches(f, r);
    if (!any) fail(text, "matches no run of the sweep");
    by_key[f.key].push_back(std::move(f));
  }
  std::vector<SweepRun> out;
  for (const auto& r : runs) {
    bool all = true;
    for (const auto& [key, alternatives] : by_key) {
      bool one = false;
      for (const auto& f : alternatives) one = one || matches(f, r);
      all = all && one;
    }
    if (all) out.push_back(r);
  }
  if (out.empty()) throw ConfigError("sweep --only: the filters together match no run");
  return out;
}

}  // namespace shoal::sweep
