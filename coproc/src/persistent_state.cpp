#include "ftsim/coproc/persistent_state.h"

#include "ftsim/voter/vote.h"

namespace ftsim::coproc {

void PersistentState::add(std::string prefix, Source source) {
  sources_.emplace_back(std::move(prefix), std::move(source));
}

void PersistentState::forEach(const Visitor& f) const {
  for (const auto& [prefix, source] : sources_)
    source([&](std::string_view name, std::span<std::byte> bytes) {
      f(prefix + "/" + std::string(name), bytes);
    });
}

StateReport PersistentState::report() const {
  StateReport r;
  forEach([&](std::string_view name, std::span<std::byte> bytes) {
    const voter::Digest d =
        voter::digest({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
    r.regions.push_back({std::string(name), bytes.size(), d.low, d.high});
  });
  return r;
}

}  // namespace ftsim::coproc
