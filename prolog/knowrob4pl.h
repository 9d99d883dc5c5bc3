// What the KnowRob foreign files (knowrob4pl.cpp, knowrob_rdf4pl.cpp, knowrob_join4pl.cpp,
// knowrob_poses4pl.cpp) share: a cursor held with its connection and the arguments bound on
// entry, the atom cache of repeating columns, and the readers of names, classes and times
// (SPEC §9), so that every KnowRob predicate reads an argument the same way.
//
// Each nondeterministic predicate holds its cursor together with the connection it reads
// from (destroyed after the cursor) and which of its arguments were bound on entry
// (pushed into SQL, so not unified again: a bound knowrob:'Bowl' matched class Bowl in
// SQL).
#pragma once

#include <SWI-Prolog.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "db/store.h"
#include "prolog/pl_support.h"
#include "prolog/store4pl.h"
#include "reasoner/query.h"

namespace placekb::pl::knowrob {

// Columns whose values repeat from row to row (episode, type) go through an AtomCache,
// which saves the atom-table lookup of PL_unify_chars when the text is the previous
// row's.
struct AtomCache {
  AtomCache() = default;
  AtomCache(const AtomCache&) = delete;
  AtomCache& operator=(const AtomCache&) = delete;
  ~AtomCache() {
    if (cached) PL_unregister_atom(cached);
  }
  bool unify(term_t t, std::string_view s) {
    if (!cached || s != text) {
      atom_t a = PL_new_atom_mbchars(REP_UTF8, s.size(), s.data());
      if (!a) throw Raised{};
      if (cached) PL_unregister_atom(cached);
      cached = a;  // PL_new_atom_* returns a registered reference
      text.assign(s);
    }
    return check(PL_unify_atom(t, cached));
  }
  std::string text;
  atom_t cached = 0;
};

// A cursor with its connection (destroyed after the cursor) and the arguments bound on
// entry.

template <class C>
struct Held {
  template <class... F>
  explicit Held(std::shared_ptr<Connection> c, const F&... filter)
      : conn(std::move(c)), cursor(conn->session, filter...) {}
  bool next() { return cursor.next(); }
  std::shared_ptr<Connection> conn;
  C cursor;
  std::array<bool, 6> bound{};
  std::array<AtomCache, 2> cache;  // [0] episode, [1] type or class
};

inline bool bound(term_t t) {
  return !PL_is_variable(t);
}

template <class C, class F>
std::unique_ptr<Held<C>> hold(const F& filter, term_t a0, int arity) {
  auto h = std::make_unique<Held<C>>(connection(), filter);
  for (int i = 0; i < arity && i < 6; ++i) h->bound[i] = bound(a0 + i);
  return h;
}

// Unifies t with text unless it was bound on entry.
inline bool out_atom(const std::array<bool, 6>& b, term_t a0, int i, std::string_view s) {
  return b[i] || unify_atom(a0 + i, s);
}
inline bool out_atom(const std::array<bool, 6>& b, term_t a0, int i, std::string_view s,
                     AtomCache& cache) {
  return b[i] || cache.unify(a0 + i, s);
}

// ---- names (SPEC §9), defined in knowrob4pl.cpp ------------------------------------------

const functor_t& colon_functor();

// An instance, event or episode name: an atom or string (a full IRI gives its local
// name), or Prefix:Local (log:'Bowl_10xN6').
std::string get_name(term_t t);
std::optional<std::string> get_opt_name(term_t t);

// The IRI Prefix:Local stands for, through the store's namespaces; "Prefix:Local" itself
// when the prefix is unknown (an IRI no stored class has).
std::string expand(const db::Store& store, const std::string& prefix, const std::string& local);

// A type argument: a plain atom (by local name), Prefix:Local or a full IRI (exactly
// that IRI), 'prefix:Local' in one atom as Prefix:Local when the prefix is known.
reasoner::TypeRef get_class(const db::Store& store, term_t t);
std::optional<reasoner::TypeRef> get_opt_class(const db::Store& store, term_t t);

// A time: a number, or a KnowRob timepoint name ('timepoint_40.054924', log:'timepoint_..'
// or the full IRI). type_error(number, T) otherwise.
double get_time(term_t t);
std::optional<double> get_opt_time(term_t t);

}  // namespace placekb::pl::knowrob
