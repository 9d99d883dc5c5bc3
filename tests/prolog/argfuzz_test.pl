% Argument fuzz: every exported predicate of library(placekb) (the optional foreign ones
% included when loaded) is called N times (default 10000, $PLACEKB_ARGFUZZ_N) with random
% terms: unbound, atoms, numbers, strings, compounds, partial and cyclic lists, cyclic
% terms, huge lists. The process must not crash, and every exception must be an
% error(Formal, Context) term with a bound Formal. Each call runs under a time limit and
% at most a few solutions are asked for, so enumerations of the fixture stay short.
%
% Skipped on purpose: placekb_open/1,2 and placekb_close/0,1 and placekb_use/1 with a
% handle (they would switch the fixture store away; placekb_close/1 and placekb_use/1
% get only non-handle terms), and placekb_ingest/2 calls whose path argument names an
% existing file or directory.
:- use_module(library(plunit)).
:- use_module(library(placekb)).
:- use_module(library(random)).
:- use_module(library(time)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(placekb_test_util).

:- dynamic bad_error/3, outcome/2.

setup :-
    open_synthetic_store(Db, m1, 20, 200),
    nb_setval(argfuzz_db, Db),
    set_random(seed(20261212)).

cleanup :-
    catch(placekb_close, _, true),
    nb_getval(argfuzz_db, Db),
    remove_store(Db).

calls_per_predicate(N) :-
    (   getenv('PLACEKB_ARGFUZZ_N', A), atom_number(A, N0) -> N = N0 ; N = 10000 ).

% ---- random terms ---------------------------------------------------------------------
atom_pool([m1, u_0, 'Obj_1', 'Bowl', 'Cup', 'GraspingSomething', 'NIL', '', foo, [],
           'knowrob:Bowl', 'http://knowrob.org/kb/knowrob.owl#Bowl', 'ÿ\x1\', true, false,
           episode, entity, map, surface, right, left, read_only, '/nonexistent/x.db']).

random_term(_, T) :- random_between(0, 15, K), K =< 1, !, T = _.   % unbound, often
random_term(D, T) :-
    random_between(0, 13, K),
    random_term(K, D, T).

random_term(0, _, T) :- atom_pool(P), random_member(T, P).
random_term(1, _, T) :- random_member(T, [0, 1, -1, 7, 3000, 9223372036854775807,
                                            -9223372036854775808, 170141183460469231731687303715884105728]).
random_term(2, _, T) :- random_member(T, [0.0, -0.0, 0.5, 1.0e308, -1.0e-308, 12.5, 1.5NaN, inf]),
    !.
random_term(3, _, T) :- random_member(T, ["", "m1", "Obj_1", "knowrob:Bowl", "ÿ€"]).
random_term(4, D, T) :-                       % compound
    D > 0, !, D1 is D - 1,
    random_member(F, [f, knowrob, (:), pose, [], '-', '[|]', option, read_only, dt, seed, k]),
    random_between(1, 4, Ar), length(As, Ar),
    maplist(random_term(D1), As),
    T =.. [F|As].
random_term(5, D, T) :-                       % proper short list
    D > 0, !, D1 is D - 1,
    random_between(0, 4, L), length(T, L), maplist(random_term(D1), T).
random_term(6, _, T) :- T = [a|_].             % partial list
random_term(7, _, T) :- T = [a, b|T].          % cyclic list
random_term(8, _, T) :- T = f(T, 1).           % cyclic term
random_term(9, _, T) :- random_member(N, [1000, 100000]), numlist(1, N, T).   % huge list
random_term(10, _, T) :- random_member(T, [knowrob:'Bowl', knowrob:'GraspingSomething',
                                            kitchen:'KITCHEN', m1:'Obj_1', 1:2, _:_]).
random_term(11, D, T) :-                       % an options-like list
    D > 0, !, D1 is D - 1,
    random_member(F, [read_only, replace, keep_going, jobs, k, seed, samples, human, kitchen,
                      context, table, episode, type, object_type, frame, resolution, foo]),
    random_term(D1, A), O =.. [F, A], T = [O].
random_term(12, _, T) :- random_member(T, [1.0Inf, -1.0Inf, 1.5NaN]), !.
random_term(13, _, T) :- random_member(T, [pose(1,2,3,0,0,0,1), [1,2,3], [1.0,2.0,3.0,0,0,0,1],
                                            'NIL', point(1,2)]).
random_term(_, D, T) :- random_term(0, D, T).

% ---- which predicates, and which calls are skipped -------------------------------------
fuzzed(Name/Ar) :-
    module_property(placekb, exports(Ex)),
    member(Name/Ar, Ex),
    \+ memberchk(Name/Ar, [placekb_open/1, placekb_open/2, placekb_close/0]).

skip_call(placekb_close, [H]) :- \+ \+ is_handle(H).
skip_call(placekb_use, [H]) :- \+ \+ is_handle(H).
skip_call(placekb_ingest, [P|_]) :- \+ \+ names_file(P).

is_handle(H) :- var(H), !.
is_handle(H) :- blob(H, B), B \== text.
names_file(P) :- var(P), !, fail.
names_file(P) :- ( atom(P) ; string(P) ), !, catch((exists_file(P) ; exists_directory(P)), _, fail).
names_file(P) :- is_list(P), member(X, P), names_file(X).

% ---- one call --------------------------------------------------------------------------
fuzz_call(Name, Ar) :-
    length(Args, Ar),
    maplist(random_term(3), Args),
    (   skip_call(Name, Args)
    ->  count(skipped)
    ;   G =.. [Name|Args],
        catch(call_with_time_limit(5, ignore(limit(3, placekb:G))), E, true),
        classify(E, Name/Ar, G)
    ).

classify(E, _, _) :- var(E), !, count(ok).
classify(time_limit_exceeded, _, _) :- !, count(timeout).
classify(error(F, _), _, _) :- nonvar(F), !, count(error).
classify(E, PI, G) :-
    count(bad),
    (   aggregate_all(count, bad_error(PI, _, _), N), N < 3
    ->  copy_term(G, G1), assertz(bad_error(PI, G1, E))
    ;   true
    ).

count(K) :-
    (   retract(outcome(K, N)) -> N1 is N + 1 ; N1 = 1 ),
    assertz(outcome(K, N1)).

fuzz_predicate(Name/Ar) :-
    calls_per_predicate(N),
    forall(between(1, N, _), fuzz_call(Name, Ar)),
    % Re-open the fixture if a call closed it (placekb_close/1 on the current handle).
    (   catch(placekb_current(_), _, fail) -> true
    ;   nb_getval(argfuzz_db, Db), placekb_open(Db)
    ).

:- begin_tests(argfuzz, [setup(setup), cleanup(cleanup)]).

test(every_exported_predicate, [true(Bad == [])]) :-
    findall(PI, fuzzed(PI), PIs),
    assertion(PIs \== []),
    maplist(fuzz_predicate, PIs),
    findall(K-N, outcome(K, N), Outcomes),
    length(PIs, NP),
    format(user_error, "argfuzz: ~w predicates, outcomes ~w~n", [NP, Outcomes]),
    findall(PI-G-E, bad_error(PI, G, E), Bad),
    forall(member(B, Bad), format(user_error, "non-ISO error: ~q~n", [B])).

:- end_tests(argfuzz).
