% The KnowRob users' queries on library(placekb), timed warm (bench/knowrob.sh).
%   swipl knowrob_bench.pl STORE
% Each query is written as a user writes it, a plain conjunction in a clause, so the
% library's goal expansion compiles it as it would compile the user's file. Prints
% `query NAME answers N seconds S` (S: the median of the timed runs after a warm one).
:- use_module(library(placekb)).
:- use_module(library(statistics)).
:- initialization(main, main).

occurs(Ev) :-
    u_occurs(_, Ev, _, _).
grasp(Ev) :-
    ep_inst(E), u_occurs(E, Ev, _S, _T), event_type(Ev, knowrob:'GraspingSomething'),
    acted_on(Ev, knowrob:'Bowl').
subclass(O) :-
    obj_type(O, knowrob:'Container').
action(Ev) :-
    u_occurs(_, Ev, knowrob:'Action', _, _).
temporal(G-C) :-
    u_occurs(E, G, S, T), event_type(G, knowrob:'GraspingSomething'),
    u_occurs(E, C, S2, T2), event_type(C, knowrob_sim:'TouchingSituation'),
    S2 =< T, S =< T2.

:- include(knowrob_bench_common).

main :-
    current_prolog_flag(argv, [Store|_]),
    placekb_open(Store, [read_only(true)]),
    run_all,
    % Prolog's own floor for the subclass row: the same number of answers from
    % between/3 through the same aggregate_all/3, no store involved.
    aggregate_all(count, subclass(_), N),
    nb_setval(floor_n, N),
    time_query(floor).

floor(X) :-
    nb_getval(floor_n, N),
    between(1, N, X).
