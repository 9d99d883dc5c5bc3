% The queries KnowRob users write (knowrob_robcog, knowrob_sim_games, KnowRob's
% temporal.pl, the thesis's CRAM export), run on placekb and on SWI-Prolog semweb over
% the same real logs and ontologies (../shared/data/robcog, ../shared/data/knowrob):
% the answer bags must be equal (SPEC §9).
%
% The semweb side states KnowRob's rdf_has-based definitions in this file's own words,
% with SPEC §9's reference semantics for types: a bound type is rdfs_individual_of/2, an
% unbound one the asserted rdf:type without owl:NamedIndividual. Answers are compared
% in placekb's form: IRIs as local names, timepoints as seconds, literals as atoms, the
% experiment in an episode position as the episode's name (u_0).
:- use_module(library(plunit)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/rdfs)).
:- use_module(library(placekb)).
:- use_module(placekb_test_util).

:- rdf_register_prefix(knowrob, 'http://knowrob.org/kb/knowrob.owl#').
:- rdf_register_prefix(knowrob_sim, 'http://knowrob.org/kb/knowrob_sim.owl#').
:- rdf_register_prefix(knowrob_u, 'http://knowrob.org/kb/knowrob_u.owl#').
:- rdf_register_prefix(log, 'http://knowrob.org/kb/unreal_log.owl#').

logs(['robcog/u_0_EventData.owl', 'robcog/u_1_EventData.owl', 'robcog/u_2_EventData.owl']).
ontologies(['knowrob/knowrob.owl', 'knowrob/knowrob_sim.owl', 'knowrob/knowrob_u.owl',
            'knowrob/unreal_events.owl']).

:- ( logs(L), ontologies(O), append(L, O, All), forall(member(F, All), shared_file_or_skip(F, _)) ).

setup :-
    logs(Ls), ontologies(Os),
    maplist([R, P]>>shared_file_or_skip(R, P), Ls, LogPaths),
    maplist([R, P]>>shared_file_or_skip(R, P), Os, OntoPaths),
    temp_store(Db),
    nb_setval(knowrob_semweb_db, Db),
    placekb_open(Db, [create(true)]),
    placekb_ingest(OntoPaths, []),
    placekb_ingest(LogPaths, []),
    forall(member(P, LogPaths), rdf_load(P, [graph(P), silent(true)])),
    forall(member(P, OntoPaths), rdf_load(P, [graph(P), silent(true)])).

cleanup :-
    placekb_close,
    forall(rdf_graph(G), rdf_unload_graph(G)),
    nb_getval(knowrob_semweb_db, Db),
    remove_store(Db).

% ---- the semweb side -------------------------------------------------------------------

:- rdf_meta
    sw_type(r, r), sw_event_type(r, r), sw_obj_type(r, r), sw_acted_on(r, r),
    sw_in_contact(r, r, r), sw_only_in_contact(r, r, r), sw_u_occurs(r, r, -, -),
    sw_u_occurs5(r, r, r, -, -), sw_u_inst_name(r, -), sw_subclass(r, r).

% The experiment individual as placekb names the episode: its knowrob:experiment.
sw_tag(Exp, Tag) :-
    rdf_has(Exp, knowrob:experiment, literal(L)),
    ( L = type(_, Tag) -> true ; Tag = L ).
sw_ep_inst(Tag) :-
    rdf_has(E, rdf:type, knowrob:'UnrealExperiment'),
    sw_tag(E, Tag).

% Bound type: rdfs_individual_of; unbound: asserted, without NamedIndividual, and (for
% the enumeration of instances) without TimePoints and the logs' own declarations.
sw_type(I, T) :-
    nonvar(T), !,
    rdfs_individual_of(I, T).
sw_type(I, T) :-
    rdf_has(I, rdf:type, T),
    \+ rdf_equal(T, owl:'NamedIndividual').

sw_individual(I) :-
    rdf_has(I, rdf:type, owl:'NamedIndividual'),
    rdf_global_id(log:_, I),
    \+ rdf_has(I, rdf:type, knowrob:'TimePoint').

sw_event_type(E, T) :- sw_individual(E), sw_type(E, T), is_event(E).
sw_obj_type(O, T) :- sw_individual(O), sw_type(O, T).
is_event(E) :- rdf_has(E, knowrob:startTime, _), !.

sw_u_occurs(Ep, Ev) :- rdf_has(Ep, knowrob:subAction, Ev).
sw_u_occurs(Ep, Ev, S, T) :-
    rdf_has(Ep, knowrob:subAction, Ev),
    rdf_has(Ev, knowrob:startTime, S),
    rdf_has(Ev, knowrob:endTime, T).
sw_u_occurs5(Ep, Ev, Type, S, T) :-
    sw_u_occurs(Ep, Ev, S, T),
    sw_type(Ev, Type).
sw_acted_on(Ev, T) :-
    rdf_has(Ev, knowrob:objectActedOn, O),
    sw_type(O, T).
sw_in_contact(Ev, T1, T2) :-
    rdf_has(Ev, knowrob_sim:inContact, O1),
    rdf_has(Ev, knowrob_sim:inContact, O2), O1 \== O2,
    sw_type(O1, T1), sw_type(O2, T2).
% The documented intent: the object of type T1 touches exactly one other, of type T2.
sw_only_in_contact(Ev, T1, T2) :-
    rdf_has(Ev, knowrob_sim:inContact, O1),
    sw_type(O1, T1),
    findall(O2, ( rdf_has(Ev, knowrob_sim:inContact, O2), O2 \== O1 ), Os),
    sort(Os, [P]),
    sw_type(P, T2).
sw_u_inst_name(C, N) :-
    sw_type(I, C),
    sw_individual(I),
    iri_xml_namespace(I, _, N).
sw_task_context(Ev, TC) :-
    rdf_has(Ev, knowrob:taskContext, literal(L)),
    ( L = type(_, TC) -> true ; TC = L ).
% Named classes only (placekb leaves restriction classes out).
sw_subclass(C, S) :-
    rdfs_subclass_of(C, S),
    \+ rdf_is_bnode(C), \+ rdf_is_bnode(S),
    \+ rdf_equal(S, rdfs:'Resource').

sw_seconds(TP, S) :-
    iri_xml_namespace(TP, _, L),
    atom_concat('timepoint_', A, L),
    atom_number(A, S).
sw_interval(I, [S, E]) :-
    rdf_has(I, knowrob:startTime, TS), sw_seconds(TS, S),
    rdf_has(I, knowrob:endTime, TE), sw_seconds(TE, E).
sw_event_interval(I, V) :-
    rdfs_individual_of(I, knowrob:'Event'),
    sw_interval(I, V).

% ---- normalisation ---------------------------------------------------------------------

norm(X, X) :- var(X), !.
norm(X, Y) :- number(X), !, Y is float(X).
norm(literal(L), Y) :- !, ( L = type(_, V) -> true ; L = lang(_, V) -> true ; V = L ), norm(V, Y).
norm(X, Y) :- is_list(X), !, maplist(norm, X, Y).
norm(X, Y) :-
    atom(X), sub_atom(X, _, _, _, '://'), !,
    iri_xml_namespace(X, _, L),
    (   atom_concat('timepoint_', A, L), atom_number(A, N)
    ->  Y is float(N)
    ;   Y = L
    ).
norm(X, Y) :- compound(X), !, X =.. [F|As], maplist(norm, As, Bs), Y =.. [F|Bs].
norm(X, X).

% Goals are data here, so rdf_meta's (and placekb's) goal expansion is applied now.
bag(Template, Goal, Bag) :-
    expand_goal(Goal, G),
    findall(T, ( call(G), norm(Template, T) ), L),
    msort(L, Bag).

% same(PlacekbTemplate^PlacekbGoal, SemwebTemplate^SemwebGoal, -Answers). A template
% A-B^Goal reads as A-(B^Goal); split/3 takes it apart either way.
same(PQ, SQ, N) :-
    split(PQ, PT, PG),
    split(SQ, ST, SG),
    bag(PT, PG, P),
    bag(ST, SG, S),
    length(P, N),
    (   P == S
    ->  true
    ;   length(S, NS),
        format(user_error, "~nplacekb ~w answers, semweb ~w~n", [N, NS]),
        subtract(P, S, OnlyP), subtract(S, P, OnlyS),
        format(user_error, "only placekb: ~q~nonly semweb: ~q~n", [OnlyP, OnlyS]),
        fail
    ).

split(T^G, T, G) :- !.
split(A-R, A-T, G) :- split(R, T, G).

xryo(X) :- rdf_global_id(log:'UnrealExperiment_xRyo', X).

:- begin_tests(knowrob_semweb, [setup(setup), cleanup(cleanup)]).

test(ep_inst, [true(N == 3)]) :-
    same(E^ep_inst(E), E^sw_ep_inst(E), N).
test(ep_tag, [true(N == 3)]) :-
    same(E-T^ep_tag(E, T), T-T^( sw_ep_inst(E0), rdf_has(X, knowrob:experiment, _),
                                 sw_tag(X, T), T == E0 ), N).
test(u_occurs_2, [true(N == 94)]) :-
    same(E-Ev^u_occurs(E, Ev), T-Ev^( sw_u_occurs(X, Ev), sw_tag(X, T) ), N).
test(u_occurs_2_experiment, [true(N == 68)]) :-
    xryo(X),
    same(Ev^u_occurs('UnrealExperiment_xRyo', Ev), Ev^sw_u_occurs(X, Ev), N).
test(u_occurs_4, [true(N == 94)]) :-
    same(E-Ev-S-T^u_occurs(E, Ev, S, T),
         Tag-Ev-S-T^( sw_u_occurs(X, Ev, S, T), sw_tag(X, Tag) ), N).
test(u_occurs_4_forms) :-
    xryo(X),
    forall(member(Ep, ['UnrealExperiment_xRyo', log:'UnrealExperiment_xRyo', X, u_0]),
           ( same(Ev-S-T^u_occurs(Ep, Ev, S, T), Ev-S-T^sw_u_occurs(X, Ev, S, T), N),
             assertion(N == 68) )).
test(grasp_bowl, [true(N == 6)]) :-
    same(Ev^( u_occurs(_, Ev, _, _), event_type(Ev, knowrob:'GraspingSomething'),
              acted_on(Ev, knowrob:'Bowl') ),
         Ev^( sw_u_occurs(_, Ev, _, _), sw_type(Ev, knowrob:'GraspingSomething'),
              sw_acted_on(Ev, knowrob:'Bowl') ), N).
test(grasp_spatula_none, [true(N == 0)]) :-
    same(Ev^( u_occurs(_, Ev, _, _), event_type(Ev, knowrob:'GraspingSomething'),
              acted_on(Ev, knowrob:'Spatula') ),
         Ev^( sw_u_occurs(_, Ev, _, _), sw_type(Ev, knowrob:'GraspingSomething'),
              sw_acted_on(Ev, knowrob:'Spatula') ), N).
test(u_inst_name_bowl, [true(N == 6)]) :-
    same(X^u_inst_name(knowrob:'Bowl', X), X^sw_u_inst_name(knowrob:'Bowl', X), N).
test(u_task_context, [true(N == 94)]) :-
    same(E-C^u_task_context(E, C), E-C^sw_task_context(E, C), N).
test(u_task_context_bound) :-
    u_task_context(log:'GraspingSomething_n58J', 'Grasp_Bowl_10xN6'), !.
test(event_type_grasp, [true(N == 9)]) :-
    same(E^event_type(E, knowrob:'GraspingSomething'), E^sw_type(E, knowrob:'GraspingSomething'), N).
test(event_type_touch, [true(N == 85)]) :-
    same(E^event_type(E, knowrob_sim:'TouchingSituation'),
         E^sw_type(E, knowrob_sim:'TouchingSituation'), N).
test(event_type_knowrob_u_touch, [true(N == 0)]) :-
    same(E^event_type(E, knowrob_u:'TouchingSituation'),
         E^sw_type(E, knowrob_u:'TouchingSituation'), N).
test(event_type_event_subclasses, [true(N == 97)]) :-
    same(E^event_type(E, knowrob:'Event'), E^sw_type(E, knowrob:'Event'), N).
test(event_type_of_event, [true(N == 1)]) :-
    rdf_global_id(log:'GraspingSomething_n58J', G),
    same(T^event_type(log:'GraspingSomething_n58J', T), T^sw_type(G, T), N).
test(event_type_unbound, [true(N == 97)]) :-
    same(E-T^event_type(E, T), E-T^sw_event_type(E, T), N).
test(obj_type_bowl, [true(N == 6)]) :-
    same(O^obj_type(O, knowrob:'Bowl'), O^sw_type(O, knowrob:'Bowl'), N).
test(obj_type_container, [true(N == 12)]) :-
    same(O^obj_type(O, knowrob:'Container'), O^sw_type(O, knowrob:'Container'), N).
test(obj_type_unbound, [true(N == 139)]) :-
    same(O-T^obj_type(O, T), O-T^sw_obj_type(O, T), N).
test(experiments_then_u_occurs, [true(N == 94)]) :-
    same(X-Ev^( obj_type(X, knowrob:'UnrealExperiment'), u_occurs(X, Ev, _, _) ),
         X-Ev^( sw_type(X, knowrob:'UnrealExperiment'), sw_u_occurs(X, Ev, _, _) ), N).
test(experiments_ep_tag, [true(N == 3)]) :-
    same(X-T^( obj_type(X, knowrob:'UnrealExperiment'), ep_tag(X, T) ),
         X-T^( sw_type(X, knowrob:'UnrealExperiment'), sw_tag(X, T) ), N).
test(acted_on_container, [true(N == 2)]) :-
    same(E^acted_on(E, knowrob:'Container'), E^sw_acted_on(E, knowrob:'Container'), N).
test(acted_on_unbound, [true(N == 9)]) :-
    same(E-T^acted_on(E, T), E-T^sw_acted_on(E, T), N).
test(in_contact_sink_spoon, [true(N == 25)]) :-
    same(E^in_contact(E, knowrob:'Sink', knowrob:'Spoon'),
         E^sw_in_contact(E, knowrob:'Sink', knowrob:'Spoon'), N).
test(in_contact_unbound, [true(N == 170)]) :-
    same(E-A-B^in_contact(E, A, B), E-A-B^sw_in_contact(E, A, B), N).
test(in_contact_bowl_container, [true(N == 6)]) :-
    same(E^in_contact(E, knowrob:'Bowl', knowrob:'Container'),
         E^sw_in_contact(E, knowrob:'Bowl', knowrob:'Container'), N).
test(in_contact_partner_of_spoon, [true(N == 26)]) :-
    same(E-T^( u_occurs(_, E, _, _), event_type(E, knowrob_sim:'TouchingSituation'),
               in_contact(E, T, knowrob:'Spoon') ),
         E-T^( sw_u_occurs(_, E, _, _), sw_type(E, knowrob_sim:'TouchingSituation'),
               sw_in_contact(E, T, knowrob:'Spoon') ), N).
test(only_in_contact_spoon_sink, [true(N == 25)]) :-
    same(E^only_in_contact(E, knowrob:'Spoon', knowrob:'Sink'),
         E^sw_only_in_contact(E, knowrob:'Spoon', knowrob:'Sink'), N).
test(only_in_contact_bowl_island, [true(N == 6)]) :-
    same(E^( u_occurs(_, E, _, _), only_in_contact(E, knowrob:'Bowl', knowrob:'Island') ),
         E^( sw_u_occurs(_, E, _, _), sw_only_in_contact(E, knowrob:'Bowl', knowrob:'Island') ), N).
test(only_in_contact_spoon_bowl, [true(N == 0)]) :-
    same(E^only_in_contact(E, knowrob:'Spoon', knowrob:'Bowl'),
         E^sw_only_in_contact(E, knowrob:'Spoon', knowrob:'Bowl'), N).
test(u_occurs_5_action, [true(N == 9)]) :-
    same(Ev-S^u_occurs(_, Ev, knowrob:'Action', S, _),
         Ev-S^sw_u_occurs5(_, Ev, knowrob:'Action', S, _), N).
test(u_occurs_5_knowrob_u, [true(N == 0)]) :-
    same(Ev^u_occurs(_, Ev, knowrob_u:'TouchingSituation', _, _),
         Ev^sw_u_occurs5(_, Ev, knowrob_u:'TouchingSituation', _, _), N).
test(u_occurs_5_event, [true(N == 94)]) :-
    same(Ev^u_occurs(_, Ev, knowrob:'Event', _, _),
         Ev^sw_u_occurs5(_, Ev, knowrob:'Event', _, _), N).
test(u_occurs_5_unbound, [true(N == 94)]) :-
    same(Ev-T^u_occurs(_, Ev, T, _, _), Ev-T^sw_u_occurs5(_, Ev, T, _, _), N).
test(cram_base_bowl, [true(N == 6)]) :-
    same(O-E^( ep_inst(P), obj_type(O, knowrob:'Bowl'), u_occurs(P, E, _, _),
               obj_type(E, knowrob:'GraspingSomething'), object_acted_on(E, O) ),
         O-E^( rdf_has(P, rdf:type, knowrob:'UnrealExperiment'), sw_type(O, knowrob:'Bowl'),
               sw_u_occurs(P, E, _, _), sw_type(E, knowrob:'GraspingSomething'),
               rdf_has(E, knowrob:objectActedOn, O) ), N).
test(cram_from_location, [true(N == 2)]) :-
    same(O-S^( ep_inst(P), obj_type(O, knowrob:'Bowl'), u_occurs(P, E, Start, _),
               obj_type(E, knowrob:'GraspingSomething'), object_acted_on(E, O),
               event_type(TE, knowrob_sim:'TouchingSituation'),
               objects_in_contact(TE, O, S),
               u_occurs(P, TE, TS, TT), time_between(Start, TS, TT) ),
         O-S^( rdf_has(P, rdf:type, knowrob:'UnrealExperiment'), sw_type(O, knowrob:'Bowl'),
               sw_u_occurs(P, E, Start, _), sw_type(E, knowrob:'GraspingSomething'),
               rdf_has(E, knowrob:objectActedOn, O),
               sw_type(TE, knowrob_sim:'TouchingSituation'),
               rdf_has(TE, knowrob_sim:inContact, O), rdf_has(TE, knowrob_sim:inContact, S),
               O \== S, sw_u_occurs(P, TE, TS, TT),
               sw_seconds(Start, V), sw_seconds(TS, A), sw_seconds(TT, B), A =< V, V =< B ), N).
test(cram_to_location, [true(N == 6)]) :-
    same(O-S^( ep_inst(P), obj_type(O, knowrob:'Bowl'), u_occurs(P, E, _, End),
               obj_type(E, knowrob:'GraspingSomething'), object_acted_on(E, O),
               event_type(TE, knowrob_sim:'TouchingSituation'),
               objects_in_contact(TE, O, S),
               u_occurs(P, TE, TS, TT), time_term(End, ES), EW is ES + 1,
               time_between(EW, TS, TT) ),
         O-S^( rdf_has(P, rdf:type, knowrob:'UnrealExperiment'), sw_type(O, knowrob:'Bowl'),
               sw_u_occurs(P, E, _, End), sw_type(E, knowrob:'GraspingSomething'),
               rdf_has(E, knowrob:objectActedOn, O),
               sw_type(TE, knowrob_sim:'TouchingSituation'),
               rdf_has(TE, knowrob_sim:inContact, O), rdf_has(TE, knowrob_sim:inContact, S),
               O \== S, sw_u_occurs(P, TE, TS, TT),
               sw_seconds(End, V0), V is V0 + 1, sw_seconds(TS, A), sw_seconds(TT, B),
               A =< V, V =< B ), N).
test(owl_subclass_of_checks) :-
    assertion(\+ owl_subclass_of(knowrob:'Island', knowrob:'IslandArea')),
    assertion(owl_subclass_of(knowrob:'Sink', knowrob:'Container')),
    assertion(owl_subclass_of(knowrob:'Sink', knowrob:'Sink')).
test(owl_subclass_of_subs, [true(N == 77)]) :-
    same(X^owl_subclass_of(X, knowrob:'Container'), X^sw_subclass(X, knowrob:'Container'), N).
test(owl_subclass_of_supers) :-
    same(X^owl_subclass_of(knowrob:'Cup', X), X^sw_subclass(knowrob:'Cup', X), N),
    assertion(N > 10).
test(interval_of_event, [true(I == [40.054924, 53.80619])]) :-
    interval(log:'GraspingSomething_n58J', I).
test(interval_of_experiment, [true(I =@= [0.0, 75.816933])]) :-
    interval('UnrealExperiment_xRyo', I).
test(interval_enumerates_events, [true(N == 97)]) :-
    same(I-V^interval(I, V), I-V^sw_event_interval(I, V), N).
test(comp_duration_grasps, [true(N == 9)]) :-
    same(G-D^( u_occurs(_, G, _, _), event_type(G, knowrob:'GraspingSomething'),
               comp_duration(G, D) ),
         G-D^( sw_u_occurs(_, G, _, _), sw_type(G, knowrob:'GraspingSomething'),
               sw_interval(G, [S, E]), D is E - S ), N).
test(touch_during_grasp, [true(N == 33)]) :-
    same(G-C^( u_occurs(E, G, _, _), event_type(G, knowrob:'GraspingSomething'),
               u_occurs(E, C, _, _), event_type(C, knowrob_sim:'TouchingSituation'),
               interval_during(C, G) ),
         G-C^( sw_u_occurs(E, G, _, _), sw_type(G, knowrob:'GraspingSomething'),
               sw_u_occurs(E, C, _, _), sw_type(C, knowrob_sim:'TouchingSituation'),
               sw_interval(C, [B0, E0]), sw_interval(G, [B1, E1]), B1 =< B0, E0 =< E1 ), N).
test(grasp_overlaps_touch, [true(N == 87)]) :-
    same(G-C^( u_occurs(E, G, _, _), event_type(G, knowrob:'GraspingSomething'),
               u_occurs(E, C, _, _), event_type(C, knowrob_sim:'TouchingSituation'),
               interval_overlaps(G, C) ),
         G-C^( sw_u_occurs(E, G, _, _), sw_type(G, knowrob:'GraspingSomething'),
               sw_u_occurs(E, C, _, _), sw_type(C, knowrob_sim:'TouchingSituation'),
               sw_interval(G, [B0, E0]), sw_interval(C, [B1, E1]), B0 =< E1, E0 >= B1 ), N).
test(temporal_join_as_written, [true(N == 87)]) :-
    same(G-C^( u_occurs(E, G, S, T), event_type(G, knowrob:'GraspingSomething'),
               u_occurs(E, C, S2, T2), event_type(C, knowrob_sim:'TouchingSituation'),
               S2 =< T, S =< T2 ),
         G-C^( sw_u_occurs(E, G, S0, T0), sw_type(G, knowrob:'GraspingSomething'),
               sw_u_occurs(E, C, S1, T1), sw_type(C, knowrob_sim:'TouchingSituation'),
               sw_seconds(S0, S), sw_seconds(T0, T), sw_seconds(S1, S2), sw_seconds(T1, T2),
               S2 =< T, S =< T2 ), N).
test(grasps_before_grasps, [true(N == 7)]) :-
    same(G-H^( u_occurs(E, G, _, _), event_type(G, knowrob:'GraspingSomething'),
               u_occurs(E, H, _, _), event_type(H, knowrob:'GraspingSomething'),
               interval_before(G, H) ),
         G-H^( sw_u_occurs(E, G, _, _), sw_type(G, knowrob:'GraspingSomething'),
               sw_u_occurs(E, H, _, _), sw_type(H, knowrob:'GraspingSomething'),
               sw_interval(G, [_, E0]), sw_interval(H, [B1, _]), E0 < B1 ), N).
test(time_between_42, [true(N == 7)]) :-
    same(Ev^( u_occurs(_, Ev, S, T), time_between(42.0, S, T) ),
         Ev^( sw_u_occurs(_, Ev, S, T), sw_seconds(S, A), sw_seconds(T, B), A =< 42, 42 =< B ),
         N).
test(during_42, [true(N == 7)]) :-
    same(Ev^( u_occurs(_, Ev, _, _), interval_during(42.0, Ev) ),
         Ev^( sw_u_occurs(_, Ev, S, T), sw_seconds(S, A), sw_seconds(T, B), A =< 42, 42 =< B ),
         N).
test(time_between_timepoints, [true(N == 1)]) :-
    same(Ev^( u_occurs(log:'UnrealExperiment_xRyo', Ev, S, _),
              time_between(S, 'timepoint_40.054924', 'timepoint_53.80619'),
              event_type(Ev, knowrob:'GraspingSomething') ),
         Ev^( xryo(X), sw_u_occurs(X, Ev, S, _), sw_seconds(S, V), 40.054924 =< V,
              V =< 53.80619, sw_type(Ev, knowrob:'GraspingSomething') ), N).
test(interval_end_after_70, [true(N == 9)]) :-
    same(Ev^( u_occurs(_, Ev, _, _), interval_end(Ev, E), E > 70 ),
         Ev^( sw_u_occurs(_, Ev, _, T), sw_seconds(T, E), E > 70 ), N).
test(time_term_forms) :-
    assertion(time_term('timepoint_40.054924', 40.054924)),
    rdf_global_id(log:'timepoint_40.054924', TP),
    assertion(time_term(TP, 40.054924)),
    assertion(time_between(42, 'timepoint_40.054924', 'timepoint_53.80619')),
    assertion(\+ time_between(39, 40, 53)),
    assertion(\+ interval_before([1, 2], [2, 3])),
    assertion(interval_before([1, 2], [2.5, 3])),
    assertion(interval_overlaps([1, 2], [2, 3])),
    assertion(interval_overlaps([2, 3], [1, 2])),
    assertion(\+ interval_during([41], [40, 53])),
    assertion(interval_during([41, 42], [40])),
    comp_duration(log:'GraspingSomething_n58J', D),
    assertion(abs(D - 13.751266) < 1e-9),
    comp_duration(40, Z),
    assertion(Z =:= 0).
test(time_between_unbound, [throws(error(instantiation_error, _))]) :-
    time_between(_, 40, 53).
test(rdf_sub_actions, [true(N == 94)]) :-
    same(S-O^placekb_rdf(S, knowrob:subAction, O), S-O^rdf_has(S, knowrob:subAction, O), N).
test(rdf_experiment_tags, [true(N == 3)]) :-
    same(S-O^placekb_rdf(S, knowrob:experiment, O), S-O^rdf_has(S, knowrob:experiment, O), N).
test(rdf_types_of_bowl) :-
    rdf_global_id(log:'Bowl_10xN6', B),
    same(T^placekb_rdf(B, rdf:type, T), T^rdf(B, rdf:type, T), N),
    assertion(N == 2).
test(rdf_subclass_edges) :-
    same(S^placekb_rdf(S, rdfs:subClassOf, knowrob:'Container'),
         S^rdf(S, rdfs:subClassOf, knowrob:'Container'), N),
    assertion(N > 3).

test(rdf_export_loads_an_episode) :-
    placekb_rdf_export(u_1),
    aggregate_all(count, rdf(_, _, _, u_1), N),
    assertion(N > 100).

% Last: changes the fixture's ontologies, then restores them.
test(ontology_remove_and_reingest) :-
    nb_getval(knowrob_semweb_db, Db),
    aggregate_all(count, event_type(_, knowrob:'Event'), N0),
    assertion(N0 == 97),
    placekb_cli([ontology, remove, 'unreal_events.owl', '--db', Db]),
    sleep(0.1),                                   % the reader's pinned snapshot renews
    aggregate_all(count, event_type(_, knowrob:'Event'), N1),
    assertion(N1 == 94),                          % the experiments are Events through it
    shared_file_or_skip('knowrob/unreal_events.owl', F),
    placekb_ingest(F, []),
    placekb_ingest(F, [report(R)]),               % a no-op, and says so (18: its owl:Class count)
    assertion(R == [ontology('unreal_events.owl', unchanged, 18)]),
    aggregate_all(count, event_type(_, knowrob:'Event'), N2),
    assertion(N2 == 97).

:- end_tests(knowrob_semweb).
