% Four Prolog threads query the current store at once (each through its own
% connection) and all get the answers known by construction.
:- use_module(library(plunit)).
:- use_module(library(placekb)).
:- use_module(library(apply)).
:- use_module(placekb_test_util).

setup :-
    open_synthetic_store(Db, m1, 40, 3000),
    nb_setval(concurrency_test_db, Db).

cleanup :-
    placekb_close,
    nb_getval(concurrency_test_db, Db),
    remove_store(Db).

worker(Id, Iterations) :-
    synthetic_bowl_grasps(m1, 40, Expected),
    forall(between(1, Iterations, I),
           ( findall(Ev-S-T, ( u_occurs(m1, Ev, S, T), event_type(Ev, knowrob:'GraspingSomething'),
                               acted_on(Ev, knowrob:'Bowl') ), L),
             msort(L, Got),
             ( Got == Expected -> true ; throw(wrong(Id, bowl_grasps, Got)) ),
             K is (I * 7 + Id * 13) mod 3000,
             T is K / 10 + 0.05,
             actor_pose(m1, 'Obj_1', T, P),
             synthetic_pose(K, PE),
             ( P == PE -> true ; throw(wrong(Id, actor_pose(T), P)) ),
             aggregate_all(count, obj_type(_, _), N),
             ( N =:= 40 + 3 + 80 -> true ; throw(wrong(Id, obj_type_count, N)) ),
             once(in_contact(_, _, _))          % a cut cursor in every iteration
           )).

:- begin_tests(concurrency, [setup(setup), cleanup(cleanup)]).

test(four_threads) :-
    numlist(1, 4, Ids),
    maplist([Id, Tid]>>thread_create(worker(Id, 150), Tid, []), Ids, Tids),
    maplist([Tid, Status]>>thread_join(Tid, Status), Tids, Statuses),
    assertion(maplist(==(true), Statuses)),
    placekb_statistics(open_cursors(C)),
    assertion(C =:= 0).

% Threads started before a store switch see the new current store on their next query.
test(threads_follow_current_store) :-
    temp_store(Other),
    placekb_current(H1),
    placekb_open(Other, [create(true), handle(H2)]),
    thread_create(( findall(E, ep_inst(E), L), L == [] ), T1, []),
    thread_join(T1, S1),
    assertion(S1 == true),
    placekb_use(H1),
    thread_create(( findall(E, ep_inst(E), L2), L2 == [m1] ), T2, []),
    thread_join(T2, S2),
    assertion(S2 == true),
    placekb_close(H2),
    remove_store(Other).

:- end_tests(concurrency).
