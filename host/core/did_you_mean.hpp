#pragma once
// Suggestions for typos in configuration keys and names ("camra" -> "camera"), shared by
// every loader that names what is allowed. Start-up only (allocates).

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace ge::core {

// Optimal string alignment distance: Levenshtein plus adjacent transpositions, so the
// commonest typos ("widht", "camra", "heigth") are one edit away.
[[nodiscard]] std::size_t edit_distance(std::string_view a, std::string_view b);

// "; did you mean 'x'?" for the candidate a typo most likely meant, or "" when none is
// close enough to be a useful guess (case is ignored; short words get less slack, so "x_mm"
// does not suggest "y_mm" for "z").
[[nodiscard]] std::string did_you_mean(std::string_view word,
                                       std::span<const std::string_view> candidates);

}  // namespace ge::core
