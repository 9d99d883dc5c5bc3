% The same queries on SWI-Prolog semweb with KnowRob's rdf_has-based definitions
% (knowrob_robcog's robcog_games.pl, restated here), timed warm (bench/knowrob.sh).
%   swipl knowrob_semweb.pl ONTOLOGY_DIR LOG_DIR
% Prints `load seconds S` for rdf_load of every file, then the query lines.
:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/rdfs)).
:- use_module(library(statistics)).
:- initialization(main, main).

:- rdf_register_prefix(knowrob, 'http://knowrob.org/kb/knowrob.owl#').
:- rdf_register_prefix(knowrob_sim, 'http://knowrob.org/kb/knowrob_sim.owl#').

% knowrob_robcog: each predicate is one or two rdf_has/3 lookups.
ep_inst(E) :- rdf_has(E, rdf:type, knowrob:'UnrealExperiment').
u_occurs(Ep, Ev, S, T) :-
    rdf_has(Ep, knowrob:subAction, Ev),
    rdf_has(Ev, knowrob:startTime, S),
    rdf_has(Ev, knowrob:endTime, T).
:- rdf_meta event_type(r, r), acted_on(r, r).
event_type(Ev, T) :- rdf_has(Ev, rdf:type, T).
acted_on(Ev, T) :- rdf_has(Ev, knowrob:objectActedOn, O), rdf_has(O, rdf:type, T).
% Seconds of a timepoint IRI, as KnowRob's time_term/2 reads them.
secs(TP, S) :- iri_xml_namespace(TP, _, L), atom_concat(timepoint_, A, L), atom_number(A, S).

occurs(Ev) :-
    u_occurs(_, Ev, _, _).
grasp(Ev) :-
    ep_inst(E), u_occurs(E, Ev, _S, _T), event_type(Ev, knowrob:'GraspingSomething'),
    acted_on(Ev, knowrob:'Bowl').
subclass(O) :-
    rdfs_individual_of(O, knowrob:'Container').
action(Ev) :-
    u_occurs(_, Ev, _, _), rdfs_individual_of(Ev, knowrob:'Action').
temporal(G-C) :-
    u_occurs(E, G, S0, T0), event_type(G, knowrob:'GraspingSomething'),
    u_occurs(E, C, S1, T1), event_type(C, knowrob_sim:'TouchingSituation'),
    secs(S0, S), secs(T0, T), secs(S1, S2), secs(T1, T2),
    S2 =< T, S =< T2.

:- include(knowrob_bench_common).

main :-
    current_prolog_flag(argv, [OntoDir, LogDir|_]),
    directory_files(OntoDir, Os), directory_files(LogDir, Ls),
    findall(P, ( member(F, Os), file_name_extension(_, owl, F),
                 directory_file_path(OntoDir, F, P) ), OPs),
    findall(P, ( member(F, Ls), file_name_extension(_, owl, F),
                 directory_file_path(LogDir, F, P) ), LPs),
    append(OPs, LPs, All),
    get_time(T0),
    forall(member(P, All), rdf_load(P, [silent(true)])),
    get_time(T1),
    S is T1 - T0,
    format("load seconds ~4f~n", [S]),
    run_all.
