// Ingest from Prolog (SPEC §6): '$placekb_ingest'(+PathOrList, +Options, -Report), behind
// placekb_ingest/2 in prolog/placekb.pl (which prints the failed episodes as warnings).
// Options: kitchen(K) human(H) context(C) table(T) replace(Bool) keep_going(Bool)
// report(-Report); the defaults are ingest::Options's.
#include "ingest/ingest.h"
#include "prolog/pl_install.h"
#include "prolog/pl_support.h"
#include "prolog/store4pl.h"
#include "reasoner/placements.h"

namespace placekb::pl {

namespace {

// A list of file names, or a single one as a one-element list.
std::vector<std::string> get_paths(term_t t) {
  std::vector<std::string> out;
  if (PL_skip_list(t, 0, nullptr) == PL_LIST) {
    for_each_element(t, [&](term_t e) { out.push_back(get_must_be_text(e)); });
  } else {
    out.push_back(get_must_be_text(t));
  }
  return out;
}

// The status atom, 0 for Failed.
atom_t status_atom(ingest::EpisodeResult::Status s) {
  static const atom_t a_added = atom("added"), a_unchanged = atom("unchanged"),
                      a_replaced = atom("replaced");
  switch (s) {
    case ingest::EpisodeResult::Status::Added:
      return a_added;
    case ingest::EpisodeResult::Status::Unchanged:
      return a_unchanged;
    case ingest::EpisodeResult::Status::Replaced:
      return a_replaced;
    case ingest::EpisodeResult::Status::Failed:
      break;
  }
  return 0;
}

// Report = [episode(Name, Status, Events, Samples), ..., ontology(Name, Status, Classes),
// ...], Status = added | unchanged | replaced | failed(Message) (an ontology never fails
// alone: its error raises).
bool unify_report(term_t t, const ingest::Report& report) {
  using Status = ingest::EpisodeResult::Status;
  static const functor_t f_episode = functor("episode", 4), f_failed = functor("failed", 1);
  term_t list = PL_copy_term_ref(t);
  term_t head = PL_new_term_ref();
  term_t status = PL_new_term_ref();
  for (const auto& ep : report.episodes) {
    if (atom_t s = status_atom(ep.status)) {
      PL_put_atom(status, s);
    } else {
      term_t msg = PL_new_term_ref();
      check(PL_put_chars(msg, PL_STRING | REP_UTF8, ep.error.size(), ep.error.data()));
      check(PL_cons_functor(status, f_failed, msg));
    }
    if (!check(PL_unify_list(list, head, list)) ||
        !check(PL_unify_term(head, PL_FUNCTOR, f_episode, PL_UTF8_CHARS, ep.name.c_str(), PL_TERM,
                             status, PL_INT64, static_cast<int64_t>(ep.events), PL_INT64,
                             static_cast<int64_t>(ep.samples)))) {
      return false;
    }
  }
  static const functor_t f_ontology = functor("ontology", 3);
  for (const auto& o : report.ontologies) {
    const atom_t s = o.status == db::OntologyStatus::Unchanged  ? status_atom(Status::Unchanged)
                     : o.status == db::OntologyStatus::Replaced ? status_atom(Status::Replaced)
                                                                : status_atom(Status::Added);
    if (!check(PL_unify_list(list, head, list)) ||
        !check(PL_unify_term(head, PL_FUNCTOR, f_ontology, PL_UTF8_CHARS, o.name.c_str(), PL_ATOM,
                             s, PL_INT64, static_cast<int64_t>(o.classes)))) {
      return false;
    }
  }
  return check(PL_unify_nil(list));
}

// '$placekb_ingest'(+PathOrList, +Options, -Report)
foreign_t pl_ingest(term_t a0, int, control_t ctx) {
  return guarded(ctx, [&] {
    enum { kKitchen, kHuman, kContext, kTable, kReplace, kKeepGoing, kReport };
    static const OptionNames names{"kitchen", "human",      "context", "table",
                                   "replace", "keep_going", "report"};
    const OptionValues opt = read_options(a0 + 1, names);
    const std::vector<std::string> paths = get_paths(a0);
    ingest::Options opts;
    if (opt.has(kKitchen)) opts.kitchen = get_must_be_text(opt[kKitchen]);
    if (opt.has(kHuman)) opts.human = get_must_be_text(opt[kHuman]);
    if (opt.has(kContext)) opts.context = get_must_be_text(opt[kContext]);
    if (opt.has(kTable)) opts.table = get_must_be_text(opt[kTable]);
    if (opt.has(kReplace)) opts.replace = get_bool(opt[kReplace]);
    if (opt.has(kKeepGoing)) opts.keep_going = get_bool(opt[kKeepGoing]);
    const auto& conn = connection();
    require_writable(*conn);
    conn->unpin();
    opts.before_commit = [](const db::Store& s, int64_t id) {
      reasoner::extract_placements(s, id);
    };
    ingest::Report report = ingest::ingest_paths(conn->store, paths, opts);
    reasoner::refresh_placements(conn->store);
    return unify_report(a0 + 2, report) &&
           (!opt.has(kReport) || check(PL_unify(opt[kReport], a0 + 2)));
  });
}

}  // namespace

void install_ingest() {
  register_predicates({{"$placekb_ingest", 3, pl_ingest, kDet, "placekb_ingest", 2}});
}

}  // namespace placekb::pl
