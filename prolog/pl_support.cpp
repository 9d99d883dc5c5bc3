// Definitions of prolog/pl_support.h (the contracts are stated there).
#include "prolog/pl_support.h"

#include "reasoner/query.h"

namespace placekb::pl {

// ---- atoms and functors ---------------------------------------------------------

atom_t atom(const char* name) {
  return PL_new_atom(name);  // a registered reference, never released
}

functor_t functor(const char* name, size_t arity) {
  return PL_new_functor(atom(name), arity);
}

// ---- the predicate running on this thread ----------------------------------------

namespace {
thread_local control_t tl_current = nullptr;
}  // namespace

CurrentPredicate::CurrentPredicate(control_t ctx) noexcept : saved_(tl_current) {
  tl_current = ctx;
}
CurrentPredicate::~CurrentPredicate() {
  tl_current = saved_;
}

// ---- errors ---------------------------------------------------------------------

namespace {

// name_errors_as(): helper (name, arity) -> the (name, arity) its errors show. Filled at
// registration, before any predicate runs; read-only afterwards.
struct ShownName {
  atom_t helper;
  size_t helper_arity;
  atom_t shown;
  size_t shown_arity;
};
std::vector<ShownName>& shown_names() {
  static std::vector<ShownName> v;
  return v;
}

// Module:Name/Arity of the running foreign predicate (or of the predicate that wraps it)
// into t; t stays unbound outside one.
bool put_predicate_indicator(term_t t) {
  if (!tl_current) return true;
  predicate_t pred = PL_foreign_context_predicate(tl_current);
  atom_t name = 0;
  size_t arity = 0;
  module_t module = nullptr;
  if (!pred || !PL_predicate_info(pred, &name, &arity, &module)) return true;
  for (const ShownName& n : shown_names()) {
    if (n.helper == name && n.helper_arity == arity) {
      name = n.shown;
      arity = n.shown_arity;
      break;
    }
  }
  static const functor_t f_colon = functor(":", 2), f_slash = functor("/", 2);
  return PL_unify_term(t, PL_FUNCTOR, f_colon, PL_ATOM, PL_module_name(module), PL_FUNCTOR, f_slash,
                       PL_ATOM, name, PL_INT64, static_cast<int64_t>(arity));
}

// Raises error(Formal, context(Predicate, Message)); Message stays unbound without one.
// Returns FALSE (the exception is pending).
foreign_t raise_formal(term_t formal, std::optional<std::string_view> message) {
  static const functor_t f_error = functor("error", 2), f_context = functor("context", 2);
  term_t pi = PL_new_term_ref();
  term_t msg = PL_new_term_ref();
  term_t ex = PL_new_term_ref();
  if (!pi || !msg || !ex || !put_predicate_indicator(pi)) return FALSE;
  if (message && !PL_put_chars(msg, PL_STRING | REP_UTF8, message->size(), message->data()))
    return FALSE;
  if (!PL_unify_term(ex, PL_FUNCTOR, f_error, PL_TERM, formal, PL_FUNCTOR, f_context, PL_TERM, pi,
                     PL_TERM, msg))
    return FALSE;
  return PL_raise_exception(ex);
}

// raise_formal(), then throw Raised.
[[noreturn]] void raise_and_throw(term_t formal,
                                  std::optional<std::string_view> message = std::nullopt) {
  raise_formal(formal, message);
  throw Raised{};
}

term_t new_term() {
  term_t t = PL_new_term_ref();
  if (!t) throw Raised{};
  return t;
}

term_t string_term(std::string_view s) {
  term_t t = new_term();
  if (!PL_put_chars(t, PL_STRING | REP_UTF8, s.size(), s.data())) throw Raised{};
  return t;
}

term_t atom_term(std::string_view s) {
  term_t t = new_term();
  if (!PL_put_chars(t, PL_ATOM | REP_UTF8, s.size(), s.data())) throw Raised{};
  return t;
}

// Formal(A, B) with atom A and term B; instantiation_error when B is unbound (SWI-Prolog
// raises it for type and domain errors on unbound culprits). message, when not empty,
// goes into the context.
[[noreturn]] void raise_culprit_error(functor_t formal, const char* what, term_t culprit,
                                      std::string_view message = {}) {
  if (PL_is_variable(culprit)) throw_instantiation_error();
  term_t f = new_term();
  if (!PL_unify_term(f, PL_FUNCTOR, formal, PL_CHARS, what, PL_TERM, culprit)) throw Raised{};
  raise_and_throw(f, message.empty() ? std::nullopt : std::optional(message));
}

// The formal terms' functors.
struct Formals {
  functor_t type_error = functor("type_error", 2);
  functor_t domain_error = functor("domain_error", 2);
  functor_t existence_error = functor("existence_error", 2);
  functor_t permission_error = functor("permission_error", 3);
  functor_t placekb_error = functor("placekb_error", 1);
};
const Formals& formals() {
  static const Formals f;
  return f;
}

}  // namespace

void name_errors_as(const char* helper, size_t helper_arity, const char* shown,
                    size_t shown_arity) {
  shown_names().push_back({atom(helper), helper_arity, atom(shown), shown_arity});
}

void require_bound(term_t t) {
  if (PL_is_variable(t)) throw_instantiation_error();
}

void throw_instantiation_error() {
  term_t f = new_term();
  static const atom_t a_instantiation_error = atom("instantiation_error");
  PL_put_atom(f, a_instantiation_error);
  raise_and_throw(f);
}

void throw_type_error(const char* expected, term_t culprit) {
  raise_culprit_error(formals().type_error, expected, culprit);
}

void throw_domain_error(const char* domain, term_t culprit, std::string_view message) {
  raise_culprit_error(formals().domain_error, domain, culprit, message);
}

void throw_existence_error(const char* type, term_t culprit, std::string_view message) {
  term_t f = new_term();
  if (!PL_unify_term(f, PL_FUNCTOR, formals().existence_error, PL_CHARS, type, PL_TERM, culprit))
    throw Raised{};
  raise_and_throw(f, message.empty() ? std::nullopt : std::optional(message));
}

void throw_existence_error(const char* type, std::string_view name) {
  throw_existence_error(type, atom_term(name));
}

void throw_permission_error(const char* action, const char* type, term_t culprit,
                            std::string_view message) {
  term_t f = new_term();
  if (!PL_unify_term(f, PL_FUNCTOR, formals().permission_error, PL_CHARS, action, PL_CHARS, type,
                     PL_TERM, culprit))
    throw Raised{};
  raise_and_throw(f, message.empty() ? std::nullopt : std::optional(message));
}

void throw_placekb_error(std::string_view message) {
  term_t f = new_term();
  if (!PL_unify_term(f, PL_FUNCTOR, formals().placekb_error, PL_TERM, string_term(message)))
    throw Raised{};
  raise_and_throw(f, message);
}

foreign_t raise_error(const Error& e) {
  try {
    const std::string_view m = e.what();
    const term_t msg = string_term(m);
    term_t f = new_term();
    int ok = 0;
    switch (e.kind()) {
      case Error::Kind::NotFound:
        ok = PL_unify_term(f, PL_FUNCTOR, formals().existence_error, PL_CHARS, "placekb_object",
                           PL_TERM, msg);
        break;
      case Error::Kind::InvalidArgument:
        ok = PL_unify_term(f, PL_FUNCTOR, formals().domain_error, PL_CHARS, "placekb_argument",
                           PL_TERM, msg);
        break;
      case Error::Kind::TypeMismatch:
        ok = PL_unify_term(f, PL_FUNCTOR, formals().type_error, PL_CHARS, "placekb_value", PL_TERM,
                           msg);
        break;
      case Error::Kind::Permission:
        ok = PL_unify_term(f, PL_FUNCTOR, formals().permission_error, PL_CHARS, "access", PL_CHARS,
                           "placekb_store", PL_TERM, msg);
        break;
      default:
        ok = PL_unify_term(f, PL_FUNCTOR, formals().placekb_error, PL_TERM, msg);
        break;
    }
    if (!ok) return FALSE;
    return raise_formal(f, m);
  } catch (const Raised&) {
    return FALSE;
  }
}

namespace detail {
foreign_t raise_unknown(const char* what) noexcept {
  try {
    throw_placekb_error(what);
  } catch (...) {
  }
  return FALSE;
}
}  // namespace detail

// ---- getting arguments ----------------------------------------------------------

std::string get_text(term_t t) {
  require_bound(t);
  char* s = nullptr;
  size_t len = 0;
  if (!PL_get_nchars(t, &len, &s, CVT_ATOM | CVT_STRING | REP_UTF8)) throw_type_error("atom", t);
  return std::string(s, len);
}

std::optional<std::string> get_opt_text(term_t t) {
  if (PL_is_variable(t)) return std::nullopt;
  return get_text(t);
}

std::string get_must_be_text(term_t t) {
  require_bound(t);
  if (!PL_is_atom(t) && !PL_is_string(t)) {
    if (PL_skip_list(t, 0, nullptr) == PL_PARTIAL_LIST) throw_instantiation_error();
    char* s = nullptr;
    size_t len = 0;
    if (!PL_get_nchars(t, &len, &s, CVT_LIST | REP_UTF8)) throw_type_error("text", t);
  }
  return get_text(t);
}

double get_number(term_t t) {
  double v = 0;
  if (PL_get_float(t, &v)) return v;  // succeeds for numbers only
  require_bound(t);
  throw_type_error("number", t);
}

std::optional<double> get_opt_number(term_t t) {
  if (PL_is_variable(t)) return std::nullopt;
  return get_number(t);
}

int64_t get_int64(term_t t) {
  int64_t v = 0;
  if (PL_is_integer(t) && PL_get_int64(t, &v)) return v;
  require_bound(t);
  if (PL_is_integer(t)) {  // a bigint: an integer, but not one of 64 bits
    static const functor_t f_repr = functor("representation_error", 1);
    term_t f = new_term();
    if (!PL_unify_term(f, PL_FUNCTOR, f_repr, PL_CHARS, "int64_t")) throw Raised{};
    raise_and_throw(f);
  }
  throw_type_error("integer", t);
}

namespace {

// domain_error(between(Lo, Hi), Culprit); hi_unsigned when Hi is beyond int64.
[[noreturn]] void throw_between_error(int64_t lo, std::optional<int64_t> hi, uint64_t hi_unsigned,
                                      term_t culprit) {
  static const functor_t f_between = functor("between", 2);
  term_t l = new_term(), h = new_term(), domain = new_term(), f = new_term();
  if (!PL_put_int64(l, lo) || !(hi ? PL_put_int64(h, *hi) : PL_put_uint64(h, hi_unsigned)) ||
      !PL_cons_functor(domain, f_between, l, h) ||
      !PL_unify_term(f, PL_FUNCTOR, formals().domain_error, PL_TERM, domain, PL_TERM, culprit))
    throw Raised{};
  raise_and_throw(f);
}

}  // namespace

int64_t get_int_in(term_t t, int64_t lo, int64_t hi) {
  require_bound(t);
  if (!PL_is_integer(t)) throw_type_error("integer", t);
  int64_t v = 0;
  if (PL_get_int64(t, &v) && v >= lo && v <= hi) return v;
  throw_between_error(lo, hi, 0, t);
}

uint64_t get_seed(term_t t) {
  require_bound(t);
  if (!PL_is_integer(t)) throw_type_error("integer", t);
  int64_t s = 0;
  if (PL_get_int64(t, &s)) {
    if (s >= 0) return static_cast<uint64_t>(s);
  } else {
    uint64_t u = 0;
    if (PL_get_uint64(t, &u)) return u;
  }
  throw_between_error(0, std::nullopt, UINT64_MAX, t);
}

bool get_bool(term_t t) {
  static const atom_t a_true = atom("true"), a_false = atom("false");
  require_bound(t);
  atom_t a = 0;
  if (PL_get_atom(t, &a)) {
    if (a == a_true) return true;
    if (a == a_false) return false;
  }
  throw_type_error("boolean", t);
}

std::string get_type(term_t t) {
  static const functor_t f_colon = functor(":", 2);
  if (PL_is_functor(t, f_colon)) {
    term_t prefix = get_arg(1, t);
    if (!PL_is_atom(prefix)) throw_type_error("atom", prefix);
    return reasoner::local_type_name(get_text(get_arg(2, t)));
  }
  require_bound(t);
  if (!PL_is_atom(t) && !PL_is_string(t)) throw_type_error("type_name", t);
  return reasoner::local_type_name(get_text(t));
}

std::optional<std::string> get_opt_type(term_t t) {
  if (PL_is_variable(t)) return std::nullopt;
  return get_type(t);
}

term_t get_arg(size_t i, term_t t) {
  term_t a = PL_new_term_ref();
  if (!a || !PL_get_arg(i, t, a)) throw Raised{};
  return a;
}

// ---- lists ----------------------------------------------------------------------

// As must_be(list, L): a partial list is not yet a list (instantiation_error), anything
// else that is no proper list (cyclic, or ending in a non-list) is a type_error.
void require_list(term_t list) {
  require_bound(list);
  switch (PL_skip_list(list, 0, nullptr)) {
    case PL_LIST:
      return;
    case PL_PARTIAL_LIST:
      throw_instantiation_error();
    default:
      throw_type_error("list", list);
  }
}

// ---- options --------------------------------------------------------------------

OptionNames::OptionNames(std::initializer_list<const char*> names) {
  if (names.size() > 64) throw Error(Error::Kind::Internal, "more than 64 option names");
  for (const char* n : names) atoms_.push_back(atom(n));
}

std::string OptionNames::list() const {
  std::string out;
  for (atom_t a : atoms_) {
    size_t len = 0;
    const char* text = PL_atom_nchars(a, &len);  // the names are ASCII (OptionNames' callers)
    if (!out.empty()) out += ", ";
    if (text) out.append(text, len);
  }
  return out;
}

int OptionNames::index(atom_t name) const {
  for (size_t i = 0; i < atoms_.size(); ++i) {
    if (atoms_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

OptionValues read_options(term_t list, const OptionNames& names) {
  static const functor_t f_eq = functor("=", 2);
  OptionValues out;
  out.values_ = PL_new_term_refs(static_cast<int>(names.size()));
  if (!out.values_) throw Raised{};
  for_each_element(list, [&](term_t opt) {
    atom_t name = 0;
    size_t arity = 0;
    term_t value = 0;
    if (PL_is_functor(opt, f_eq)) {  // Name = Value
      term_t n = get_arg(1, opt);
      if (!PL_get_atom(n, &name)) throw_type_error("option", opt);
      value = get_arg(2, opt);
    } else if (PL_get_name_arity(opt, &name, &arity) && arity == 1) {
      value = get_arg(1, opt);
    } else {
      throw_type_error("option", opt);  // instantiation_error when opt is unbound
    }
    const int i = names.index(name);
    if (i < 0) {
      term_t n = new_term();
      PL_put_atom(n, name);
      throw_domain_error("placekb_option", opt,
                         "unknown option " + get_text(n) + "; the options are: " + names.list());
    }
    if (out.has(i)) return;
    out.present_ |= uint64_t{1} << i;
    if (!PL_put_term(out.values_ + i, value)) throw Raised{};
  });
  return out;
}

// ---- unifying results -------------------------------------------------------------

bool unify_opt_float(term_t t, const std::optional<double>& v) {
  return v ? unify_float(t, *v) : unify_atom(t, "NIL");
}

bool unify_opt_atom(term_t t, const std::optional<std::string>& v) {
  return unify_atom(t, v ? std::string_view(*v) : std::string_view("NIL"));
}

bool unify_float_list(term_t t, std::span<const double> values) {
  term_t list = PL_copy_term_ref(t);
  term_t head = PL_new_term_ref();
  for (double v : values) {
    if (!check(PL_unify_list(list, head, list)) || !unify_float(head, v)) return false;
  }
  return check(PL_unify_nil(list));
}

bool unify_floats(term_t t, functor_t f, std::initializer_list<double> values) {
  term_t args = PL_new_term_refs(static_cast<int>(values.size()));
  if (!args) throw Raised{};
  int i = 0;
  for (double v : values) {
    if (!check(PL_put_float(args + i++, v))) return false;
  }
  term_t c = PL_new_term_ref();
  return check(PL_cons_functor_v(c, f, args)) && check(PL_unify(t, c));
}

// ---- cursors --------------------------------------------------------------------

std::atomic<long>& open_cursors() {
  static std::atomic<long> n{0};
  return n;
}

}  // namespace placekb::pl
