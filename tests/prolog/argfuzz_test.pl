% Argument fuzz: every exported predicate of library(placekb) is called N times (default
% 2000 under ctest; PLACEKB_ARGFUZZ_N=10000 for the issue's long run) with random terms:
% unbound, atoms, numbers, strings, compounds, partial and cyclic lists, cyclic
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

:- dynamic bad_error/3, outcome/2, current_pi/1.

% A call that ignores call_with_time_limit/2 (an uninterruptible loop in foreign code)
% would hang the suite: a watchdog thread reports it and halts the process with 1.
hang_limit(30).
watchdog :- watchdog(-1, 0).
watchdog(Last, Since) :-
    sleep(2),
    flag(argfuzz_calls, N, N),
    get_time(Now),
    (   N =\= Last
    ->  watchdog(N, Now)
    ;   hang_limit(L), Now - Since > L, current_pi(PI)
    ->  format(user_error, "argfuzz: HANG (> ~w s, not interruptible) in a call of ~w; \
PLACEKB_ARGFUZZ_ONLY=~w PLACEKB_ARGFUZZ_TRACE=1 shows the goal~n", [L, PI, PI]),
        halt(1)
    ;   watchdog(Last, Since)
    ).

setup :-
    open_synthetic_store(Db, m1, 20, 200),
    nb_setval(argfuzz_db, Db),
    set_random(seed(20261212)),
    thread_create(watchdog, _, [detached(true)]).

cleanup :-
    catch(placekb_close, _, true),
    nb_getval(argfuzz_db, Db),
    remove_store(Db).

calls_per_predicate(N) :-
    (   getenv('PLACEKB_ARGFUZZ_N', A), atom_number(A, N0) -> N = N0 ; N = 2000 ).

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
    \+ memberchk(Name/Ar, [placekb_open/1, placekb_open/2, placekb_close/0]),
    (   getenv('PLACEKB_ARGFUZZ_ONLY', Only)        % debugging: one predicate, Name/Arity
    ->  term_to_atom(Name/Ar, Only)
    ;   true
    ).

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
        guarded_call(G, Name/Ar)
    ).

guarded_call(G, PI) :-
    (   getenv('PLACEKB_ARGFUZZ_TRACE', _)
    ->  format(user_error, "call ~W~n", [G, [max_depth(6), quoted(true)]])
    ;   true
    ),
    flag(argfuzz_calls, C, C + 1),
    catch(call_with_time_limit(5, ignore(limit(3, placekb:G))), E, true),
    classify(E, PI, G).

% The deterministic part: every argument position gets each nasty term, the others
% unbound and then a plausible atom.
nasty(T) :- T = [a, b|T].
nasty(T) :- T = f(T, 1).
nasty([a|_]).
nasty(T) :- numlist(1, 200000, T).
nasty(T) :- T = [read_only(T)].
nasty(_:_).

nasty_calls(Name/Ar) :-
    forall(( between(1, Ar, I), nasty(X), member(Fill, [unbound, m1]) ),
           ( length(Args, Ar),
             nth1(I, Args, X),
             ( Fill == m1 -> maplist([A]>>(var(A) -> A = m1 ; true), Args) ; true ),
             (   skip_call(Name, Args)
             ->  count(skipped)
             ;   G =.. [Name|Args], guarded_call(G, Name/Ar)
             ) )).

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
    retractall(current_pi(_)),
    assertz(current_pi(Name/Ar)),
    get_time(T0),
    nasty_calls(Name/Ar),
    forall(between(1, N, _), fuzz_call(Name, Ar)),
    get_time(T1),
    aggregate_all(count, bad_error(Name/Ar, _, _), NBad),
    format(user_error, "argfuzz: ~w/~w: ~D calls in ~2f s, ~D non-ISO errors kept~n",
           [Name, Ar, N, T1 - T0, NBad]),
    forall(bad_error(Name/Ar, G, E),
           format(user_error, "argfuzz: non-ISO error ~W from ~W~n",
                  [E, [max_depth(8), quoted(true)], G, [max_depth(6), quoted(true)]])),
    % Re-open the fixture if a call closed it (placekb_close/1 on the current handle).
    (   catch(placekb_current(_), _, fail) -> true
    ;   nb_getval(argfuzz_db, Db), placekb_open(Db)
    ).

:- begin_tests(argfuzz, [setup(setup), cleanup(cleanup)]).

test(every_exported_predicate, [true(Bad == [])]) :-
    findall(PI, fuzzed(PI), PIs0),
    % placekb_learn/1 last: a cyclic options list hangs it (reported), and the watchdog
    % then ends the run; every other predicate has been checked by then.
    msort(PIs0, PIs1),
    (   selectchk(placekb_learn/1, PIs1, PIs2) -> append(PIs2, [placekb_learn/1], PIs) ; PIs = PIs1 ),
    assertion(PIs \== []),
    maplist(fuzz_predicate, PIs),
    findall(K-N, outcome(K, N), Outcomes),
    length(PIs, NP),
    format(user_error, "argfuzz: ~w predicates, outcomes ~w~n", [NP, Outcomes]),
    findall(PI-G-E, bad_error(PI, G, E), Bad),
    forall(member(B, Bad), format(user_error, "non-ISO error: ~q~n", [B])).

:- end_tests(argfuzz).
