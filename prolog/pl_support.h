// Shared helpers for placekb's SWI-Prolog foreign files (prolog/*4pl.cpp).
//
// Every foreign predicate body runs inside guarded(): no C++ exception may reach
// SWI-Prolog (9.0.4 aborts the process when one does). guarded() maps
//   placekb::Error   -> the ISO error term for its Kind (see base/error.h),
//   std::bad_alloc   -> resource_error(memory),
//   anything else    -> error(placekb_error(Msg), _).
// Argument helpers raise the Prolog exception themselves (type_error(atom, X) ...) and
// then throw Raised, which guarded() turns into a plain FALSE with the exception pending.
//
// How to add a predicate in another file (e.g. prolog/learn4pl.cpp):
//
//   #include "prolog/pl_support.h"
//   namespace {
//   foreign_t pl_my_pred(term_t a0, int, control_t) {        // my_pred(+Type, -N)
//     return placekb::pl::guarded([&] {
//       const placekb::db::Store& store = placekb::pl::current_store();
//       std::string type = placekb::pl::get_type(a0);
//       return PL_unify_int64(a0 + 1, count_things(store, type));
//     });
//   }
//   }  // namespace
//   extern "C" void placekb_install_learn() {
//     PL_register_foreign_in_module("placekb", "my_pred", 2, (pl_function_t)pl_my_pred,
//                                   PL_FA_VARARGS);
//   }
//
// install_placekb4pl() calls placekb_install_learn() and placekb_install_costmap() when
// they are linked in (they are weak here). Export the predicate from prolog/placekb.pl.
// Nondeterministic predicates use nondet<Cursor>() below.
#pragma once

#include <SWI-Prolog.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <new>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"
#include "db/store.h"

extern "C" {
// Defined by prolog/learn4pl.cpp and prolog/costmap4pl.cpp when those files exist.
__attribute__((weak)) void placekb_install_learn();
__attribute__((weak)) void placekb_install_costmap();
}

namespace placekb::pl {

// Thrown after a Prolog exception has been raised (PL_raise_exception and friends):
// guarded() returns FALSE so that Prolog sees the pending exception.
struct Raised {};

// ---- the current store ----------------------------------------------------------
//
// The calling Prolog thread's own connection to the current store (placekb_open/1,2).
// Each thread lazily opens its own db::Store on the current store's path (see
// placekb4pl.cpp for why). Raises existence_error(placekb_store, current) when no
// store is open. The reference stays valid for the whole foreign call; a cursor that
// outlives the call holds current_store_ptr() instead.
const db::Store& current_store();
std::shared_ptr<const db::Store> current_store_ptr();

// ---- errors (all throw Raised after raising the Prolog exception) ----------------
[[noreturn]] void throw_type_error(const char* expected, term_t culprit);
// instantiation_error when t is unbound; the getters call it before converting.
void require_bound(term_t t);
[[noreturn]] void throw_domain_error(const char* domain, term_t culprit);
[[noreturn]] void throw_existence_error(const char* type, term_t culprit);
[[noreturn]] void throw_existence_error(const char* type, std::string_view name);
[[noreturn]] void throw_permission_error(const char* action, const char* type, term_t culprit);
// error(placekb_error(Msg), _)
[[noreturn]] void throw_placekb_error(std::string_view message);
// Raises the Prolog exception for e (no throw); returns FALSE.
foreign_t raise_error(const Error& e);
// A pending exception from a failed PL_* call becomes Raised; plain failure stays false.
inline bool check(int rc) {
  if (!rc && PL_exception(0)) throw Raised{};
  return rc != 0;
}

// ---- getting arguments ----------------------------------------------------------
// Text from an atom or string (type_error(text, X) otherwise; instantiation_error if unbound).
std::string get_text(term_t t);
// nullopt when t is unbound.
std::optional<std::string> get_opt_text(term_t t);
double get_number(term_t t);  // integer or float, type_error(number, X)
std::optional<double> get_opt_number(term_t t);
int64_t get_int64(term_t t);  // type_error(integer, X)
bool get_bool(term_t t);      // true/false/on/off, type_error(boolean, X)
// A list of texts, or a single text as a one-element list.
std::vector<std::string> get_text_list(term_t t);
// A type name given as 'GraspingSomething', knowrob:'GraspingSomething' (any prefix),
// 'knowrob:GraspingSomething' or a full IRI; returns the local name.
std::string get_type(term_t t);
std::optional<std::string> get_opt_type(term_t t);

// ---- unifying results (false on failure to unify) ---------------------------------
inline bool unify_atom(term_t t, std::string_view s) {
  return check(PL_unify_chars(t, PL_ATOM | REP_UTF8, s.size(), s.data()));
}
inline bool unify_string(term_t t, std::string_view s) {
  return check(PL_unify_chars(t, PL_STRING | REP_UTF8, s.size(), s.data()));
}
inline bool unify_float(term_t t, double v) {
  return check(PL_unify_float(t, v));
}
inline bool unify_int64(term_t t, int64_t v) {
  return check(PL_unify_int64(t, v));
}
// The atom 'NIL' for a missing value (the thesis CSV's convention), else the number.
bool unify_opt_float(term_t t, const std::optional<double>& v);
bool unify_opt_atom(term_t t, const std::optional<std::string>& v);
bool unify_float_list(term_t t, std::span<const double> values);
bool unify_atom_list(term_t t, const std::vector<std::string>& values);

// ---- the foreign boundary --------------------------------------------------------
template <class F>
foreign_t guarded(F&& f) noexcept {
  try {
    return static_cast<foreign_t>(f());
  } catch (const Raised&) {
    return FALSE;
  } catch (const Error& e) {
    return raise_error(e);
  } catch (const std::bad_alloc&) {
    return PL_resource_error("memory");
  } catch (const std::exception& e) {
    try {
      throw_placekb_error(e.what());
    } catch (...) {
    }
    return FALSE;
  } catch (...) {
    try {
      throw_placekb_error("unknown C++ exception");
    } catch (...) {
    }
    return FALSE;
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
// into its SQL), Cursor::next() steps it, emit(cursor) unifies the arguments with the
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
  foreign_t rc = guarded([&]() -> foreign_t {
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
