% A USemLog (RobCoG 2021) event log, <id>_ED.owl, is an episode (SPEC §12): the KnowRob
% predicates on the real one, checked against SWI-Prolog's own RDF/XML parser
% (library(semweb/rdf_db)) reading the same file. Its objects are untyped until a
% semantic map types them, so nothing here asks for object classes.
:- use_module(library(plunit)).
:- use_module(library(lists)).
:- use_module(library(semweb/rdf_db)).
:- use_module(library(placekb)).
:- use_module(placekb_test_util).

:- rdf_register_prefix(knowrob, 'http://knowrob.org/kb/knowrob.owl#').
:- rdf_register_prefix(knowrob_sim, 'http://knowrob.org/kb/knowrob_sim.owl#').

episode_file('usemlog/1d08d2a80-b711-11eb-aa6a-eba4eb72d71d_ED.owl').

:- episode_file(F), shared_file_or_skip(F, _).

setup :-
    episode_file(F),
    shared_file_or_skip(F, Owl),
    temp_store(Db),
    nb_setval(usemlog_test_db, Db),
    placekb_open(Db, [create(true)]),
    placekb_ingest(Owl, []),
    rdf_load(Owl, [graph(usemlog), format(xml), silent(true)]).

cleanup :-
    placekb_close,
    rdf_unload_graph(usemlog),
    nb_getval(usemlog_test_db, Db),
    remove_store(Db).

% ---- the independent side: rdf_db -----------------------------------------------------

local(IRI, Local) :-
    atomic_list_concat(Parts, '#', IRI),
    last(Parts, Local).

time_of(TimePoint, T) :-
    local(TimePoint, L),
    atom_concat('timepoint_', N, L),
    atom_number(N, T0),
    T is float(T0).

rdf_experiment(X) :-
    rdf(X, rdf:type, knowrob:'AmevaExperiment').

% The events of the episode: the experiment's knowrob:subAction individuals.
rdf_event(Ev, Type, S, E) :-
    rdf_experiment(X),
    rdf(X, knowrob:subAction, I),
    rdf(I, rdf:type, TypeIRI),
    TypeIRI \== 'http://www.w3.org/2002/07/owl#NamedIndividual',
    rdf(I, knowrob:startTime, TS), rdf(I, knowrob:endTime, TE),
    local(I, Ev), local(TypeIRI, Type),
    time_of(TS, S), time_of(TE, E).

% ---- the store -------------------------------------------------------------------------

:- begin_tests(usemlog, [setup(setup), cleanup(cleanup)]).

% No knowrob:experiment literal: the name is the file's id, the experiment's local name.
test(episode_name, [true(Es == [Name])]) :-
    rdf_experiment(X),
    \+ rdf(X, knowrob:experiment, _),
    local(X, Name),
    findall(E, ep_inst(E), Es).

test(episode_times) :-
    rdf_experiment(X),
    rdf(X, knowrob:startTime, TS), time_of(TS, S0),
    rdf(X, knowrob:endTime, TE), time_of(TE, E0),
    ep_inst(Ep),
    ep_start_end_time(Ep, S, E),
    assertion(S =:= S0),
    assertion(E =:= E0).

test(events_with_types_and_times, [true(Got == Expected)]) :-
    findall(Ev-Type-S-E, rdf_event(Ev, Type, S, E), L0), msort(L0, Expected),
    length(Expected, 50),
    findall(Ev-Type-S-E, ( u_occurs(_, Ev, S, E), event_type(Ev, Type) ), L1),
    msort(L1, Got).

test(event_counts, [true(Counts == [25, 25])]) :-
    findall(N, ( member(T, [knowrob:'TouchingSituation', knowrob:'SupportedBySituation']),
                 aggregate_all(count, u_occurs(_, _, T, _, _), N) ),
            Counts).

% The experiment is the episode, not one of its events; it names the episode too.
test(experiment_is_no_event) :-
    rdf_experiment(X), local(X, Exp),
    assertion(\+ u_occurs(_, Exp, _, _)),
    assertion(event_type(Exp, 'AmevaExperiment')),
    aggregate_all(count, u_occurs(Exp, _, _, _), N),
    assertion(N == 50),
    assertion(interval(Exp, [_, _])).

test(supported_by, [true(Got == Expected)]) :-
    findall(O-Su-S-E,
            ( rdf(I, knowrob:isSupported, OI), rdf(I, knowrob:isSupporting, SuI),
              rdf(I, knowrob:startTime, TS), rdf(I, knowrob:endTime, TE),
              local(OI, O), local(SuI, Su), time_of(TS, S), time_of(TE, E) ),
            L0),
    msort(L0, Expected),
    length(Expected, 25),
    findall(O-Su-S-E, supported_by(O, Su, S, E), L1), msort(L1, Got).

test(objects_in_contact, [true(Got == Expected)]) :-
    findall(Ev-A-B,
            ( rdf(I, knowrob:inContact, AI), rdf(I, knowrob:inContact, BI), AI \== BI,
              local(I, Ev), local(AI, A), local(BI, B) ),
            L0),
    sort(L0, Expected),
    length(Expected, 50),
    findall(Ev-A-B, objects_in_contact(Ev, A, B), L1), msort(L1, Got).

test(task_as_triple, [true(Got == Expected)]) :-
    findall(S-O, rdf(S, knowrob:performedTask, O), Expected),
    Expected = [_],
    findall(S-O, placekb_rdf(S, knowrob:performedTask, O), Got).

% Its individuals are ameva_log:; log: stays the 2016 logs' namespace although the file
% binds log: to ameva_log (SPEC §12).
test(ameva_log_prefix) :-
    rdf_experiment(X), local(X, Exp),
    assertion(placekb_rdf(ameva_log:Exp, knowrob:performedTask, ameva_log:'StackCupsInIAI')),
    assertion(\+ placekb_rdf(_, knowrob:performedTask, log:'StackCupsInIAI')).

:- end_tests(usemlog).

% SPEC §12: the 2016 logs' knowrob_sim: event classes and properties and USemLog's
% knowrob: ones match each other, in either spelling; other namespaces do not.
setup_both :-
    episode_file(F),
    shared_file_or_skip(F, Owl),
    shared_file_or_skip('robcog/u_0_EventData.owl', U0),
    temp_store(Db),
    nb_setval(usemlog_test_db, Db),
    placekb_open(Db, [create(true)]),
    placekb_ingest(Owl, []),
    placekb_ingest(U0, []),
    rdf_load(Owl, [graph(usemlog), format(xml), silent(true)]),
    rdf_load(U0, [graph(u_0), format(xml), silent(true)]).

cleanup_both :-
    placekb_close,
    rdf_unload_graph(usemlog),
    rdf_unload_graph(u_0),
    nb_getval(usemlog_test_db, Db),
    remove_store(Db).

:- begin_tests(usemlog_and_2016, [setup(setup_both), cleanup(cleanup_both)]).

rdf_touching(Ev) :-
    (   rdf(I, rdf:type, knowrob:'TouchingSituation')
    ;   rdf(I, rdf:type, knowrob_sim:'TouchingSituation')
    ),
    local(I, Ev).

test(touching_in_either_namespace) :-
    findall(Ev, rdf_touching(Ev), L0), msort(L0, Expected),
    length(Expected, N), assertion(N > 25),
    forall(member(T, [knowrob:'TouchingSituation', knowrob_sim:'TouchingSituation',
                      'http://knowrob.org/kb/knowrob_sim.owl#TouchingSituation']),
           ( findall(Ev, event_type(Ev, T), L1), msort(L1, Got),
             assertion(Got == Expected) )),
    assertion(\+ event_type(_, knowrob_u:'TouchingSituation')).

test(in_contact_property_in_either_namespace) :-
    findall(S-O, ( rdf(S, knowrob:inContact, O) ; rdf(S, knowrob_sim:inContact, O) ), L0),
    msort(L0, Expected),
    forall(member(P, [knowrob:inContact, knowrob_sim:inContact]),
           ( findall(S-O, placekb_rdf(S, P, O), L1), msort(L1, Got),
             assertion(Got == Expected) )).

:- end_tests(usemlog_and_2016).
