% The knowrob_robcog queries on the real u_0 log, checked against SWI-Prolog's own
% RDF/XML parser (library(semweb/rdf_db)) reading the same file.
:- use_module(library(plunit)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(semweb/rdf_db)).
:- use_module(library(placekb)).
:- use_module(placekb_test_util).

:- rdf_register_prefix(knowrob, 'http://knowrob.org/kb/knowrob.owl#').
:- rdf_register_prefix(knowrob_sim, 'http://knowrob.org/kb/knowrob_sim.owl#').

:- shared_file_or_skip('robcog/u_0_EventData.owl', _).

setup :-
    shared_file_or_skip('robcog/u_0_EventData.owl', Owl),
    temp_store(Db),
    nb_setval(knowrob_test_db, Db),
    placekb_open(Db, [create(true)]),
    placekb_ingest(Owl, []),
    rdf_load(Owl, [graph(u_0), format(xml), silent(true)]).

cleanup :-
    placekb_close,
    rdf_unload_graph(u_0),
    nb_getval(knowrob_test_db, Db),
    forall(member(Suffix, ['', '-wal', '-shm']),
           ( atom_concat(Db, Suffix, F), ( exists_file(F) -> delete_file(F) ; true ) )).

% ---- the independent side: rdf_db -----------------------------------------------------

local(IRI, Local) :-
    atomic_list_concat(Parts, '#', IRI),
    last(Parts, Local).

time_of(TimePoint, T) :-
    local(TimePoint, L),
    atom_concat('timepoint_', N, L),
    atom_number(N, T0),
    T is float(T0).

% The events of the episode: the experiment's knowrob:subAction individuals.
rdf_event(Ev, Type, S, E) :-
    rdf(X, rdf:type, knowrob:'UnrealExperiment'),
    rdf(X, knowrob:subAction, I),
    rdf(I, knowrob:startTime, TS),
    rdf(I, rdf:type, TypeIRI),
    TypeIRI \== 'http://www.w3.org/2002/07/owl#NamedIndividual',
    rdf(I, knowrob:endTime, TE),
    local(I, Ev), local(TypeIRI, Type),
    time_of(TS, S), time_of(TE, E).

rdf_bowl_grasps(Sorted) :-
    findall(Ev-S-E,
            ( rdf(I, rdf:type, knowrob:'GraspingSomething'),
              rdf(I, knowrob:objectActedOn, O),
              rdf(O, rdf:type, knowrob:'Bowl'),
              rdf(I, knowrob:startTime, TS), rdf(I, knowrob:endTime, TE),
              local(I, Ev), time_of(TS, S), time_of(TE, E) ),
            L),
    msort(L, Sorted).

% ---- the store -------------------------------------------------------------------------

bowl_grasps(Form, EventType, Sorted) :-
    findall(Ev-S-T,
            ( u_occurs(E, Ev, S, T), event_type(Ev, EventType), acted_on(Ev, Form),
              E == u_0 ),
            L),
    msort(L, Sorted).

:- begin_tests(knowrob, [setup(setup), cleanup(cleanup)]).

test(bowl_grasps, [true(Got == Expected)]) :-
    rdf_bowl_grasps(Expected),
    Expected = [_|_],
    bowl_grasps(knowrob:'Bowl', knowrob:'GraspingSomething', Got).

test(bowl_grasps_type_spellings) :-
    rdf_bowl_grasps(Expected),
    forall(member(EvT-ObjT, [ 'GraspingSomething'-'Bowl',
                              'knowrob:GraspingSomething'-'knowrob:Bowl',
                              'http://knowrob.org/kb/knowrob.owl#GraspingSomething'-
                              'http://knowrob.org/kb/knowrob.owl#Bowl',
                              "GraspingSomething"-"Bowl" ]),
           ( bowl_grasps(ObjT, EvT, Got), assertion(Got == Expected) )).

test(episode, [true(Es == [Name])]) :-
    rdf(X, rdf:type, knowrob:'UnrealExperiment'),
    rdf(X, knowrob:experiment, literal(L)),
    ( L = type(_, Name0) -> true ; Name0 = L ),
    atom_string(Name, Name0),
    findall(E, ep_inst(E), Es).

test(episode_times) :-
    rdf(X, rdf:type, knowrob:'UnrealExperiment'),
    rdf(X, knowrob:startTime, TS), time_of(TS, S0),
    ep_start_end_time(u_0, S, _End),
    assertion(S =:= S0),
    (   rdf(X, knowrob:endTime, TE)
    ->  time_of(TE, E0), ep_start_end_time(u_0, _, E), assertion(E =:= E0)
    ;   true
    ).

test(all_events_with_types_and_times, [true(Got == Expected)]) :-
    findall(Ev-Type-S-E, rdf_event(Ev, Type, S, E), L0), msort(L0, Expected),
    findall(Ev-Type-S-E, ( u_occurs(u_0, Ev, S, E), event_type(Ev, Type) ), L1),
    msort(L1, Got).

test(u_occurs_5_matches_4, [true(A == B)]) :-
    findall(Ev-S-E, u_occurs(u_0, Ev, knowrob:'GraspingSomething', S, E), A0), msort(A0, A),
    findall(Ev-S-E, ( u_occurs(u_0, Ev, S, E), event_type(Ev, 'GraspingSomething') ), B0),
    msort(B0, B).

test(u_occurs_in_time_order) :-
    findall(S, u_occurs(u_0, _, S, _), Ss),
    msort(Ss, Sorted),
    assertion(Ss == Sorted).

test(object_acted_on, [true(Got == Expected)]) :-
    findall(Ev-O, ( rdf(I, knowrob:objectActedOn, OI), local(I, Ev), local(OI, O) ), L0),
    msort(L0, Expected),
    findall(Ev-O, object_acted_on(Ev, O), L1), msort(L1, Got).

test(objects_in_contact_symmetric, [true(Got == Expected)]) :-
    findall(Ev-A-B,
            ( rdf(I, knowrob_sim:inContact, AI), rdf(I, knowrob_sim:inContact, BI), AI \== BI,
              local(I, Ev), local(AI, A), local(BI, B) ),
            L0),
    sort(L0, Expected),
    findall(Ev-A-B, objects_in_contact(Ev, A, B), L1), msort(L1, Got).

test(obj_type_of_bowls, [true(Got == Expected)]) :-
    findall(B, ( rdf(I, rdf:type, knowrob:'Bowl'), local(I, B) ), L0), msort(L0, Expected),
    findall(B, obj_type(B, knowrob:'Bowl'), L1), msort(L1, Got).

test(obj_type_bound_instance) :-
    rdf_bowl_grasps([Ev-_-_|_]),
    obj_type(Ev, T),
    assertion(T == 'GraspingSomething').

test(acted_on_returns_local_type) :-
    rdf_bowl_grasps([Ev-_-_|_]),
    acted_on(Ev, T),
    assertion(T == 'Bowl').

test(deterministic_last_answer) :-
    rdf_bowl_grasps([Ev-_-_|_]),
    event_type(Ev, T),          % one answer: no choice point left
    deterministic(Det),
    assertion(T == 'GraspingSomething'),
    assertion(Det == true).

test(placements_one_per_grasp, [true(Got == Expected)]) :-
    findall(O, ( rdf(I, rdf:type, knowrob:'GraspingSomething'),
                 rdf(I, knowrob:objectActedOn, OI), local(OI, O) ), L0),
    msort(L0, Expected),
    findall(O, placement(u_0, O, _, _, _, _), L1), msort(L1, Got).

test(placement_bowl_rows) :-
    rdf_bowl_grasps(Expected),
    length(Expected, N),
    findall(St-De, placement(u_0, _, 'Bowl', St, De, _), Rows),
    length(Rows, N),
    forall(member(storage(S, _, _, _)-destination(D, _, _, _), Rows),
           ( assertion(atom(S)), assertion(atom(D)) )).

:- end_tests(knowrob).

% obj_type(-O, +Class) is answered from memory (Connection::type_answers): a second
% ingest into the open store must show in the next call, and a cut must not leak.
:- begin_tests(knowrob_type_cache).

rdf_bowls(File, Bowls) :-
    rdf_load(File, [graph(cache_g), format(xml), silent(true)]),
    findall(B, ( rdf(I, rdf:type, knowrob:'Bowl', cache_g), local(I, B) ), Bowls),
    rdf_unload_graph(cache_g).

test(follows_ingest) :-
    shared_file_or_skip('robcog/u_0_EventData.owl', U0),
    shared_file_or_skip('robcog/u_1_EventData.owl', U1),
    rdf_bowls(U0, B0), rdf_bowls(U1, B1),
    append(B0, B1, B01), msort(B0, E0), msort(B01, E01),
    temp_store(Db),
    setup_call_cleanup(
        placekb_open(Db, [create(true)]),
        ( placekb_ingest(U0, []),
          findall(B, obj_type(B, knowrob:'Bowl'), G0a), msort(G0a, G0),
          assertion(G0 == E0),
          once(obj_type(_, knowrob:'Bowl')),
          placekb_ingest(U1, []),
          findall(B, obj_type(B, knowrob:'Bowl'), G1a), msort(G1a, G1),
          assertion(G1 == E01)
        ),
        ( placekb_close,
          forall(member(Suffix, ['', '-wal', '-shm']),
                 ( atom_concat(Db, Suffix, F), ( exists_file(F) -> delete_file(F) ; true ) )) )).

:- end_tests(knowrob_type_cache).
