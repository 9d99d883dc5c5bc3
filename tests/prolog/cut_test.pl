% Nondeterministic predicates free their cursors (and statements) when cut, when an
% exception passes through them, and when exhausted: 100k cut queries leak nothing.
:- use_module(library(plunit)).
:- use_module(library(placekb)).
:- use_module(placekb_test_util).

setup :-
    open_synthetic_store(Db, c1, 30, 200),
    nb_setval(cut_test_db, Db).

cleanup :-
    placekb_close,
    nb_getval(cut_test_db, Db),
    remove_store(Db).

stats(s(Cursors, Statements, SqliteMem, Rss)) :-
    garbage_collect,
    garbage_collect_atoms,
    placekb_statistics(open_cursors(Cursors)),
    placekb_statistics(statements(Statements)),
    placekb_statistics(sqlite_memory(SqliteMem)),
    placekb_statistics(rss(Rss)).

query(1) :- once(obj_type(_, _)).
query(2) :- once(u_occurs(_, _, _, _)).
query(3) :- once(( u_occurs(_, Ev, _, _), event_type(Ev, knowrob:'GraspingSomething') )).
query(4) :- once(in_contact(_, _, _)).
query(5) :- once(acted_on(_, 'Bowl')).
query(6) :- catch(( obj_type(_, _), throw(stop) ), stop, true).
query(7) :- once(ep_inst(_)).
query(8) :- \+ \+ ( object_acted_on(_, _), ! ).

run(N) :-
    forall(between(1, N, I), ( Q is I mod 8 + 1, query(Q) )).

:- begin_tests(cut, [setup(setup), cleanup(cleanup)]).

test(no_leak_after_100k_cut_queries) :-
    run(2000),                                   % warm up the statement pool
    stats(s(C0, S0, Q0, M0)),
    run(100000),
    stats(s(C1, S1, Q1, M1)),
    format(user_error, "~ncursors ~w -> ~w, statements ~w -> ~w, sqlite ~w -> ~w, rss ~w -> ~w~n",
           [C0, C1, S0, S1, Q0, Q1, M0, M1]),
    assertion(C0 =:= 0),
    assertion(C1 =:= 0),
    assertion(S1 =:= S0),
    assertion(Q1 - Q0 < 65536),
    (   sanitized
    ->  true          % ASan's quarantine holds freed memory: RSS says nothing there
    ;   assertion(M1 - M0 < 8 000 000)   % resident set: allow allocator noise
    ).

sanitized :-
    getenv('LD_PRELOAD', P),
    sub_atom(P, _, _, _, asan),
    !.

test(cursor_open_while_suspended) :-
    obj_type(X, _), X == 'Obj_2', !,             % the cut frees it
    placekb_statistics(open_cursors(N)),
    assertion(N =:= 0).

test(cursor_counted_while_alive) :-
    findall(N, ( obj_type(X, _), X == 'Obj_2', placekb_statistics(open_cursors(N)) ), [N1]),
    assertion(N1 =:= 1),
    placekb_statistics(open_cursors(N2)),
    assertion(N2 =:= 0).

test(exhausted_frees) :-
    findall(X, obj_type(X, _), L),
    length(L, Len),
    assertion(Len > 30),
    placekb_statistics(open_cursors(N)),
    assertion(N =:= 0).

:- end_tests(cut).
