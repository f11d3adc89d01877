// Keyword: a word of a case file that selects one value of an enum (a contact law, a test kind),
// declared once beside what it selects (e.g. contact/law_keywords.hpp); case readers, `crushlab
// keys`, the docs' key tables and the results' provenance all take the words from that list.
#pragma once
#include <string>
#include <vector>

namespace crushlab {

template <class E>
struct Keyword {
  const char* word;
  E value;
};
template <class E>
using Keywords = std::vector<Keyword<E>>;

template <class E>
std::vector<std::string> words(const Keywords<E>& k) {
  std::vector<std::string> out;
  for (const Keyword<E>& w : k) out.push_back(w.word);
  return out;
}
// The value of `word` (it must be one of the list: the reader checked it).
template <class E>
E value_of(const Keywords<E>& k, const std::string& word) {
  for (const Keyword<E>& w : k)
    if (word == w.word) return w.value;
  return k.front().value;
}
template <class E>
const char* word_of(const Keywords<E>& k, E value) {
  for (const Keyword<E>& w : k)
    if (w.value == value) return w.word;
  return k.front().word;
}

}  // namespace crushlab
