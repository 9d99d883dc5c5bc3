// The ontology side of the KnowRob queries (SPEC §9): owl_subclass_of/2 over the stored
// class closure, '$placekb_triple'/4 behind placekb_rdf/3, and '$placekb_ontologies'/1,
// over the reasoner's cursors (reasoner/query.h) and db/ontology.h.
#include "db/ontology.h"
#include "prolog/knowrob4pl.h"
#include "prolog/pl_install.h"
#include "prolog/pl_support.h"
#include "prolog/store4pl.h"
#include "reasoner/query.h"

namespace placekb::pl {

namespace {

using namespace knowrob;

// owl_subclass_of(?Sub, ?Super)
foreign_t pl_owl_subclass_of(term_t a0, int arity, control_t ctx) {
  using H = Held<reasoner::SubclassCursor>;
  return nondet<H>(
      ctx,
      [&] {
        const auto& conn = connection();
        auto sub = get_opt_class(conn->store, a0);
        auto super = get_opt_class(conn->store, a0 + 1);
        if (!sub && !super) throw_instantiation_error();
        auto h = std::make_unique<H>(conn, sub, super);
        for (int i = 0; i < arity; ++i) h->bound[i] = bound(a0 + i);
        return h;
      },
      [&](H& h) {
        return out_atom(h.bound, a0, 0, h.cursor.sub()) &&
               out_atom(h.bound, a0, 1, h.cursor.super());
      });
}

// A triple's subject, predicate or resource object: an IRI atom, a blank node, or
// Prefix:Local expanded through the store's namespaces.
std::optional<std::string> get_opt_resource(const db::Store& store, term_t t) {
  if (PL_is_variable(t)) return std::nullopt;
  if (PL_is_functor(t, colon_functor())) {
    term_t prefix = get_arg(1, t);
    if (!PL_is_atom(prefix)) throw_type_error("atom", prefix);
    return expand(store, get_text(prefix), get_text(get_arg(2, t)));
  }
  if (!PL_is_atom(t)) throw_type_error("atom", t);
  return get_text(t);
}

// '$placekb_triple'(?Graph, ?S, ?P, ?O): O is an atom (IRI or blank node) or
// literal(type(Type, Text)), literal(lang(Lang, Text)), literal(Text).
foreign_t pl_triple(term_t a0, int, control_t ctx) {
  using H = Held<reasoner::TripleCursor>;
  return nondet<H>(
      ctx,
      [&] {
        const auto& conn = connection();
        reasoner::TripleFilter f;
        f.graph = get_opt_text(a0);
        f.s = get_opt_resource(conn->store, a0 + 1);
        f.p = get_opt_resource(conn->store, a0 + 2);
        if (!PL_is_variable(a0 + 3)) {
          if (PL_is_atom(a0 + 3) || PL_is_functor(a0 + 3, colon_functor())) {
            f.o = get_opt_resource(conn->store, a0 + 3);
            f.o_is_resource = true;
          }
        }
        auto h = std::make_unique<H>(conn, f);
        for (int i = 0; i < 3; ++i) h->bound[i] = bound(a0 + i);
        h->bound[3] = f.o.has_value();
        return h;
      },
      [&](H& h) {
        static const functor_t f_literal = functor("literal", 1), f_type = functor("type", 2),
                               f_lang = functor("lang", 2);
        const auto& c = h.cursor;
        if (!(h.bound[0] || unify_atom(a0, c.graph())) || !out_atom(h.bound, a0, 1, c.s()) ||
            !out_atom(h.bound, a0, 2, c.p())) {
          return false;
        }
        if (h.bound[3]) return true;
        if (!c.literal()) return unify_atom(a0 + 3, c.o());
        term_t lit = PL_new_term_ref(), inner = PL_new_term_ref(), text = PL_new_term_ref();
        if (!unify_atom(text, c.o())) return false;
        if (!c.o_type().empty() || !c.o_lang().empty()) {
          term_t tag = PL_new_term_ref();
          const bool typed = !c.o_type().empty();
          if (!unify_atom(tag, typed ? c.o_type() : c.o_lang())) return false;
          if (!check(PL_cons_functor(inner, typed ? f_type : f_lang, tag, text))) return false;
        } else {
          if (!check(PL_put_term(inner, text))) return false;
        }
        if (!check(PL_cons_functor(lit, f_literal, inner))) return false;
        return check(PL_unify(a0 + 3, lit));
      });
}

// '$placekb_ontologies'(-Names): the file names of the stored ontologies, in ingest order.
foreign_t pl_ontologies(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&] {
    term_t list = PL_copy_term_ref(a0);
    term_t head = PL_new_term_ref();
    for (const auto& o : db::list_ontologies(current_store())) {
      if (!check(PL_unify_list(list, head, list)) || !unify_atom(head, o.name)) return false;
    }
    return check(PL_unify_nil(list));
  });
}

}  // namespace

void install_knowrob_rdf() {
  register_predicates({
      {"owl_subclass_of", 2, pl_owl_subclass_of, kNondet},
      {"$placekb_triple", 4, pl_triple, kNondet},
      {"$placekb_ontologies", 1, pl_ontologies, kDet},
  });
}

}  // namespace placekb::pl
