// The helpers of placekb's SWI-Prolog foreign files (prolog/*4pl.cpp), each defined once
// in pl_support.cpp: errors, argument getters, the list and option-list walkers,
// unifiers, the foreign boundary guarded(), the nondeterministic driver nondet() and its
// RowCursor.
//
// The foreign boundary. Every foreign predicate body runs inside guarded() (nondet()
// uses it too): no C++ exception may reach SWI-Prolog (9.0.4 aborts the process when one
// does). guarded() maps
//   placekb::Error   -> the ISO error term for its Kind (see raise_error below),
//   std::bad_alloc   -> resource_error(memory),
//   anything else    -> placekb_error(Msg).
// Argument helpers raise the Prolog exception themselves (type_error(atom, X) ...) and
// then throw Raised, which guarded() turns into a plain FALSE with the exception pending.
//
// Error terms have one shape: error(Formal, context(placekb:Name/Arity, Message)), where
// Name/Arity is the predicate the user called (guarded() records the foreign predicate;
// a helper behind a Prolog wrapper names the wrapper, see name_errors_as) and Message
// is a string, or unbound for the ISO errors that carry none. prolog/placekb.pl prints
// them (prolog:message//1). A type or domain error
// whose culprit is unbound is an instantiation_error (SWI-Prolog's rule, kept here).
// Exceptions that SWI-Prolog itself raises in a PL_* call (resource errors; see check())
// keep SWI-Prolog's shape.
//
// Adding a predicate: write it in the file of its concern (prolog/placekb4pl.cpp lists
// them), add it to that file's install_xxx()
// (pl_install.h) and to the export list of prolog/placekb.pl:
//
//   foreign_t pl_my_pred(term_t a0, int, control_t ctx) {        // my_pred(+Type, -N)
//     return guarded(ctx, [&] {
//       std::string type = get_type(a0);
//       return unify_int64(a0 + 1, count_things(current_store(), type));
//     });
//   }
//
// Nondeterministic predicates use nondet<Cursor>() below; option lists are read with
// read_options().
#pragma once

#include <SWI-Prolog.h>

#include <atomic>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <new>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"

namespace placekb::pl {

// Thrown after a Prolog exception has been raised: guarded() returns FALSE so that
// Prolog sees the pending exception.
struct Raised {};

// ---- atoms and functors ---------------------------------------------------------
// For function-local statics (`static const functor_t f = functor("pose", 3);`): the atom
// and functor are created once and live as long as the process.
atom_t atom(const char* name);
functor_t functor(const char* name, size_t arity);

// ---- errors (all throw Raised after raising the Prolog exception) ----------------
// instantiation_error when t is unbound; the getters call it before converting.
void require_bound(term_t t);
[[noreturn]] void throw_instantiation_error();
[[noreturn]] void throw_type_error(const char* expected, term_t culprit);
// domain_error(Domain, Culprit), with message (when not empty) in the context.
[[noreturn]] void throw_domain_error(const char* domain, term_t culprit,
                                     std::string_view message = {});
// existence_error(Type, Culprit), with message (when not empty) in the context.
[[noreturn]] void throw_existence_error(const char* type, term_t culprit,
                                        std::string_view message = {});
[[noreturn]] void throw_existence_error(const char* type, std::string_view name);
[[noreturn]] void throw_permission_error(const char* action, const char* type, term_t culprit,
                                         std::string_view message = {});
// error(placekb_error(Msg), context(Predicate, Msg))
[[noreturn]] void throw_placekb_error(std::string_view message);
// Raises the Prolog exception for e (no throw); returns FALSE. The formal term by Kind:
//   NotFound        -> existence_error(placekb_object, Msg)
//   InvalidArgument -> domain_error(placekb_argument, Msg)
//   TypeMismatch    -> type_error(placekb_value, Msg)
//   Permission      -> permission_error(access, placekb_store, Msg)
//   others          -> placekb_error(Msg)
foreign_t raise_error(const Error& e);
// A pending exception from a failed PL_* call becomes Raised; plain failure stays false.
inline bool check(int rc) {
  if (!rc && PL_exception(0)) throw Raised{};
  return rc != 0;
}

// ---- getting arguments ----------------------------------------------------------
// Text from an atom or string (type_error(atom, X) otherwise).
std::string get_text(term_t t);
std::optional<std::string> get_opt_text(term_t t);  // nullopt when t is unbound
// must_be(text, T) followed by get_text(T) (the file names and texts of placekb_open/2 and
// placekb_ingest/2): unbound or partial list -> instantiation_error, code or character
// list -> type_error(atom, T), anything else but an atom or string -> type_error(text, T).
std::string get_must_be_text(term_t t);
// An integer or float (type_error(number, X) otherwise, as ISO arithmetic has it).
double get_number(term_t t);
std::optional<double> get_opt_number(term_t t);
// type_error(integer, X); representation_error(int64_t) for a larger integer.
int64_t get_int64(term_t t);
// An integer in [lo, hi]: type_error(integer, X), domain_error(between(Lo, Hi), X) for an
// integer outside (a bigint included), as must_be(between(Lo, Hi), X) raises it.
int64_t get_int_in(term_t t, int64_t lo, int64_t hi);
// A seed: an integer in 0..2^64-1 (domain_error(between(0, 18446744073709551615), X)
// outside; negative seeds are not wrapped around).
uint64_t get_seed(term_t t);
bool get_bool(term_t t);  // true or false (must_be(boolean)), type_error(boolean, X)
// A type name given as 'GraspingSomething', knowrob:'GraspingSomething' (any prefix),
// 'knowrob:GraspingSomething' or a full IRI; returns the local name. type_error(type_name,
// X) for anything else, type_error(atom, P) for a prefix P that is no atom.
std::string get_type(term_t t);
std::optional<std::string> get_opt_type(term_t t);
// Argument I (1-based) of compound t, as a new term reference.
term_t get_arg(size_t i, term_t t);

// ---- lists ----------------------------------------------------------------------
// Calls f(head) for each element of the proper list `list`. instantiation_error when it
// is unbound; type_error(list, L) for a partial, cyclic or other non-list (checked before
// the walk, which would not terminate on a cyclic list, and a foreign loop cannot be
// interrupted).
void require_list(term_t list);
template <class F>
void for_each_element(term_t list, F&& f) {
  require_list(list);
  term_t tail = PL_copy_term_ref(list);
  term_t head = PL_new_term_ref();
  while (PL_get_list(tail, head, tail)) f(head);
}

// ---- options --------------------------------------------------------------------
// The option names a predicate accepts (at most 64), as atoms created once: hold it in a
// function-local static. Throws Error(Internal) for more than 64. Each predicate's list is
// the one place that says which options it takes (SPEC §11: every option list is checked).
class OptionNames {
 public:
  OptionNames(std::initializer_list<const char*> names);
  int index(atom_t name) const;  // position in the list, or -1
  std::string list() const;      // "kitchen, human, ...", for messages
  size_t size() const { return atoms_.size(); }

 private:
  std::vector<atom_t> atoms_;
};

// The values found by read_options(), by position in its OptionNames.
class OptionValues {
 public:
  bool has(int i) const { return (present_ >> i) & 1; }
  term_t operator[](int i) const { return values_ + i; }

 private:
  friend OptionValues read_options(term_t list, const OptionNames& names);
  term_t values_ = 0;
  uint64_t present_ = 0;
};

// The one option-list reader and checker of the foreign layer, used by every predicate
// that takes options (placekb.pl passes them through). They are read here rather than in
// placekb.pl with library(option), the rocksdb4pl way, for placement_costmap/3's hot path:
// nine option/3 calls cost 3.6 us there, as much as the whole query (3.8 us,
// bench/costmap.sh, components only); this walk does not show in that p50. It reads a list
// the way library(option) does: elements Name(Value) or Name = Value; the first occurrence
// of a name wins (so [role(storage)|Options] overrides Options). A name not in `names`
// raises domain_error(placekb_option, E) in the context of the predicate called (SPEC
// §11), so that a misspelt option (place([...]) for placed([...])) is not silently
// ignored. It checks the list's shape and the names only; converting the values is the
// caller's, in the order it chooses. Errors: those of require_list(), instantiation_error
// for an unbound element, type_error(option, E) for an element that is no option.
OptionValues read_options(term_t list, const OptionNames& names);

// ---- unifying results (false on failure to unify) ---------------------------------
inline bool unify_atom(term_t t, std::string_view s) {
  return check(PL_unify_chars(t, PL_ATOM | REP_UTF8, s.size(), s.data()));
}
inline bool unify_float(term_t t, double v) {
  return check(PL_unify_float(t, v));
}
inline bool unify_int64(term_t t, int64_t v) {
  return check(PL_unify_int64(t, v));
}
// The atom 'NIL' for a missing value (the thesis CSV's convention), else the value.
bool unify_opt_float(term_t t, const std::optional<double>& v);
bool unify_opt_atom(term_t t, const std::optional<std::string>& v);
bool unify_float_list(term_t t, std::span<const double> values);
// t = F(V1, ..., Vn) with float arguments, F a functor of arity values.size().
bool unify_floats(term_t t, functor_t f, std::initializer_list<double> values);

// ---- the foreign boundary --------------------------------------------------------

// The predicate that the errors of a foreign helper name: placekb.pl wraps some foreign
// predicates ('$placekb_ingest'/3 behind placekb_ingest/2), and an error's context names
// the predicate the user called, not the helper. Called at registration (pl_install.h).
void name_errors_as(const char* helper, size_t helper_arity, const char* shown, size_t shown_arity);

// The foreign predicate running on this thread (for the context of its errors); set by
// guarded() for the duration of the call.
class CurrentPredicate {
 public:
  explicit CurrentPredicate(control_t ctx) noexcept;
  ~CurrentPredicate();
  CurrentPredicate(const CurrentPredicate&) = delete;
  CurrentPredicate& operator=(const CurrentPredicate&) = delete;

 private:
  control_t saved_;
};

namespace detail {
foreign_t raise_unknown(const char* what) noexcept;  // placekb_error(What), FALSE
}

// Runs f() as the body of the foreign predicate whose control handle is ctx (see the top
// of this file); f returns true, false or (nondet() only) 2.
template <class F>
foreign_t guarded(control_t ctx, F&& f) noexcept {
  CurrentPredicate current(ctx);
  try {
    return static_cast<foreign_t>(f());
  } catch (const Raised&) {
    return FALSE;
  } catch (const Error& e) {
    return raise_error(e);
  } catch (const std::bad_alloc&) {
    return PL_resource_error("memory");
  } catch (const std::exception& e) {
    return detail::raise_unknown(e.what());
  } catch (...) {
    return detail::raise_unknown("unknown C++ exception");
  }
}

// Cursors alive in this process (debug counter behind placekb_statistics/1).
std::atomic<long>& open_cursors();

// The rows of a query read up front, stepped through by nondet(): next() is true while a
// row remains (the first call moves onto row 0). Cursors add their own binding state.
template <class Row>
struct RowCursor {
  std::vector<Row> rows;
  size_t i = 0;
  bool first = true;
  bool next() {
    if (first) {
      first = false;
      return !rows.empty();
    }
    return ++i < rows.size();
  }
  const Row& row() const { return rows[i]; }
};

// Drives a nondeterministic foreign predicate (PL_FA_NONDETERMINISTIC | PL_FA_VARARGS)
// from a lazy cursor: make() builds the cursor on the first call (bound arguments go
// into its query), Cursor::next() steps it, emit(cursor) unifies the arguments with the
// current row. The next row is fetched before returning a solution, so the last one
// exits deterministically; the cursor (and its statement) is freed on exhaustion, on
// an exception, and on PL_PRUNED (cut).
template <class Cursor, class Make, class Emit>
foreign_t nondet(control_t h, Make&& make, Emit&& emit) noexcept {
  Cursor* c = nullptr;
  auto destroy = [&] {
    if (c) {
      delete c;
      open_cursors().fetch_sub(1, std::memory_order_relaxed);
      c = nullptr;
    }
  };
  switch (PL_foreign_control(h)) {
    case PL_PRUNED:
      c = static_cast<Cursor*>(PL_foreign_context_address(h));
      destroy();
      return TRUE;
    case PL_REDO:
      c = static_cast<Cursor*>(PL_foreign_context_address(h));
      break;
    default:  // PL_FIRST_CALL
      break;
  }
  foreign_t rc = guarded(h, [&]() -> foreign_t {
    if (!c) {
      std::unique_ptr<Cursor> p = make();
      if (!p) return FALSE;
      c = p.release();
      open_cursors().fetch_add(1, std::memory_order_relaxed);
      if (!c->next()) return FALSE;
    }
    for (;;) {
      fid_t fid = PL_open_foreign_frame();
      if (!fid) throw Raised{};
      bool ok;
      try {
        ok = emit(*c);
      } catch (...) {
        PL_close_foreign_frame(fid);
        throw;
      }
      if (ok) {
        PL_close_foreign_frame(fid);
        return c->next() ? 2 : TRUE;  // 2: more rows pending
      }
      PL_rewind_foreign_frame(fid);
      PL_close_foreign_frame(fid);
      if (!c->next()) return FALSE;
    }
  });
  if (rc == 2) PL_retry_address(c);
  destroy();
  return rc;
}

}  // namespace placekb::pl
