% Errors are ISO error terms, never crashes: wrong types, unknown episodes, closed stores.
:- use_module(library(plunit)).
:- use_module(library(placekb)).
:- use_module(placekb_test_util).

setup :-
    open_synthetic_store(Db, e1, 6, 50),
    nb_setval(errors_test_db, Db).

cleanup :-
    placekb_close,
    nb_getval(errors_test_db, Db),
    remove_store(Db).

reopen :-
    nb_getval(errors_test_db, Db),
    placekb_open(Db).

:- begin_tests(errors, [setup(setup), cleanup(cleanup)]).

% ---- wrong argument types -------------------------------------------------------------

test(ep_inst_number, [throws(error(type_error(atom, 42), _))]) :-
    ep_inst(42).
test(u_occurs_start_not_number, [throws(error(type_error(number, foo), _))]) :-
    u_occurs(_, _, foo, _).
test(u_occurs_event_compound, [throws(error(type_error(atom, f(x)), _))]) :-
    u_occurs(_, f(x), _, _).
test(event_type_number, [throws(error(type_error(type_name, 7), _))]) :-
    event_type(_, 7).
test(acted_on_bad_prefix, [throws(error(type_error(atom, 1), _))]) :-
    acted_on(_, 1:'Bowl').
test(actor_pose_time_atom, [throws(error(type_error(number, noon), _))]) :-
    actor_pose(e1, 'Obj_1', noon, _).
test(actor_pose_unbound_episode, [throws(error(instantiation_error, _))]) :-
    actor_pose(_, 'Obj_1', 1.0, _).
test(actor_traj_zero_step, [throws(error(domain_error(positive_number, 0), _))]) :-
    actor_traj(e1, 'Obj_1', 0, 1, 0, _).
test(open_options_not_list, [throws(error(type_error(list, foo), _))]) :-
    placekb_open('/tmp/never.db', foo).
test(open_read_only_not_bool, [throws(error(type_error(boolean, maybe), _))]) :-
    placekb_open('/tmp/never.db', [read_only(maybe)]).
test(open_memory, [throws(error(domain_error(placekb_store_file, ':memory:'), _))]) :-
    placekb_open(':memory:').
test(ingest_option_type, [throws(error(type_error(boolean, 3), _))]) :-
    placekb_ingest('/nonexistent', [replace(3)]).
test(store_property_not_handle, [throws(error(type_error(placekb_store, foo), _))]) :-
    placekb_store_property(foo, _).

% Option lists are read by one reader for every predicate (pl_support.h, read_options):
% a partial list is an instantiation_error (as must_be(list, L)), an element that is no
% option a type_error(option, E), for placekb_open/2 and placekb_ingest/2 too (their
% options were read with library(option) before, which ignored such elements).
test(open_options_partial, [throws(error(instantiation_error, _))]) :-
    placekb_open('/tmp/never.db', [read_only(true)|_]).
test(open_options_not_option, [throws(error(type_error(option, foo), _))]) :-
    placekb_open('/tmp/never.db', [foo]).
test(ingest_options_partial, [throws(error(instantiation_error, _))]) :-
    placekb_ingest('/nonexistent', [replace(true)|_]).
test(ingest_options_not_option, [throws(error(type_error(option, foo), _))]) :-
    placekb_ingest('/nonexistent', [foo]).

% One error shape: error(Formal, context(placekb:Name/Arity, Message)); the errors that
% carry a message (here a placekb::Error from db::Store::open) had context(_, Message).
% A missing store is existence_error(placekb_store, File) (issue 15; it was
% existence_error(placekb_object, Message) before).
test(error_context_names_predicate) :-
    catch(placekb_open('/nonexistent/dir/x.db', [read_only(true)]), error(F, C), true),
    assertion(F == existence_error(placekb_store, '/nonexistent/dir/x.db')),
    C = context(PI, Msg),
    assertion(PI == placekb:placekb_open/2),
    assertion(string(Msg)),
    catch(ep_inst(42), error(_, context(PI2, _)), true),
    assertion(PI2 == placekb:ep_inst/1).

% ---- unknown names --------------------------------------------------------------------

test(actor_pose_unknown_episode, [throws(error(existence_error(episode, nope), _))]) :-
    actor_pose(nope, 'Obj_1', 1.0, _).
test(actor_pose_unknown_actor, [throws(error(existence_error(actor, 'Ghost_1'), _))]) :-
    actor_pose(e1, 'Ghost_1', 1.0, _).
test(actor_traj_unknown_episode, [throws(error(existence_error(episode, nope), _))]) :-
    actor_traj(nope, 'Obj_1', 0, 1, 0.1, _).
test(actor_pose_before_first_sample, [fail]) :-
    actor_pose(e1, 'Obj_1', -1.0, _).
test(unknown_type_fails, [fail]) :-
    obj_type(_, knowrob:'NoSuchType').

% ---- closed stores ----------------------------------------------------------------------

test(closed_store, [throws(error(existence_error(placekb_store, current), _)), cleanup(reopen)]) :-
    placekb_close,
    ep_inst(_).

test(close_twice_is_fine, [cleanup(reopen)]) :-
    placekb_close,
    placekb_close.

test(closed_handle, [throws(error(existence_error(placekb_store, _), _)), cleanup(reopen)]) :-
    placekb_current(H),
    placekb_close(H),
    placekb_use(H).

test(closed_handle_property, [true(Open == false), cleanup(reopen)]) :-
    placekb_current(H),
    placekb_close,
    placekb_store_property(H, open(Open)).

test(read_only_ingest, [throws(error(permission_error(modify, placekb_store, _), _)),
                        cleanup(reopen)]) :-
    nb_getval(errors_test_db, Db),
    placekb_open(Db, [read_only(true)]),
    placekb_ingest('/nonexistent', []).

% A choice point that outlives placekb_close keeps reading its own connection; new
% queries raise.
test(choice_point_across_close, [cleanup(reopen)]) :-
    findall(X, obj_type(X, _), All),
    findall(X, ( obj_type(X, _), ( X == 'Obj_1' -> placekb_close ; true ) ), After),
    assertion(After == All),
    catch(ep_inst(_), E, true),
    assertion(E = error(existence_error(placekb_store, current), _)).

test(handle_switch) :-
    placekb_current(H1),
    temp_store(Other),
    placekb_open(Other, [create(true), handle(H2)]),
    assertion(\+ ep_inst(_)),        % the new, empty store
    placekb_use(H1),
    assertion(ep_inst(e1)),
    placekb_close(H2),
    remove_store(Other).

% ---- correct values, known by construction ----------------------------------------------

test(actor_pose_values) :-
    forall(member(K, [0, 1, 17, 49]),
           ( T is K / 10 + 0.05,
             actor_pose(e1, 'Obj_1', T, P),
             synthetic_pose(K, Expected),
             assertion(P == Expected) )).

test(actor_traj_values) :-
    actor_traj(e1, 'Obj_1', 0.05, 0.45, 0.1, Poses),
    findall(pose(T, P), ( between(0, 4, K), T is 0.05 + K * 0.1, synthetic_pose(K, P) ), Exp),
    length(Poses, 5),
    maplist([pose(T1, P1), pose(T2, P2)]>>(assertion(abs(T1 - T2) < 1e-9), assertion(P1 == P2)),
            Poses, Exp).

test(bowl_grasps, [true(Got == Expected)]) :-
    synthetic_bowl_grasps(e1, 6, Expected),
    findall(Ev-S-T, ( u_occurs(e1, Ev, S, T), event_type(Ev, knowrob:'GraspingSomething'),
                      acted_on(Ev, knowrob:'Bowl') ), L),
    msort(L, Got).

test(performed_by_and_arm) :-
    performed_by('GraspingSomething_3', H3), assertion(H3 == 'RightHand_1'),
    performed_by('GraspingSomething_4', H4), assertion(H4 == 'LeftHand_1'),
    placement(e1, 'Obj_4', Type, _, _, Arm),
    assertion(Type == 'Bowl'),
    assertion(Arm == 'LEFT').

:- end_tests(errors).
