% How placekb_open/1,2 opens a store and how placekb's errors print (issue 15, items 7 and
% 10; SPEC section 11): a missing file is an existence_error naming it and is not created
% unless create(true) is given; a directory or a file that is no database says so, naming
% the file; every error names the predicate the user called, and print_message/2 shows it
% as a readable line, never "Unknown error term".
:- use_module(library(plunit)).
:- use_module(library(placekb)).
:- use_module(library(filesex)).
:- use_module(placekb_test_util).

% The line print_message/2 prints for E.
message_line(E, S) :-
    message_to_string(E, S).

readable(E, Prefix) :-
    message_line(E, S),
    assertion(\+ sub_string(S, _, _, _, "Unknown")),
    assertion(sub_string(S, 0, _, _, Prefix)).

:- begin_tests(store_open).

test(open1_missing_is_an_existence_error) :-
    temp_store(Db),
    catch(placekb_open(Db), E, true),
    assertion(E = error(existence_error(placekb_store, Db), context(placekb:placekb_open/2, _))),
    assertion(\+ exists_file(Db)),
    message_line(E, S),
    assertion(sub_atom(S, _, _, _, Db)),
    readable(E, "placekb_open/2: ").

test(open2_missing_read_write_and_read_only) :-
    temp_store(Db),
    forall(member(Opts, [[], [read_only(false)], [read_only(true)], [create(false)],
                         [read_only(true), create(true)]]),
           ( catch(placekb_open(Db, Opts), E, true),
             assertion(E = error(existence_error(placekb_store, Db), _)),
             assertion(\+ exists_file(Db)) )).

test(create_true_makes_an_empty_store) :-
    temp_store(Db),
    placekb_open(Db, [create(true)]),
    assertion(exists_file(Db)),
    assertion(\+ ep_inst(_)),
    placekb_close,
    placekb_open(Db),            % exists now: no create(true) needed
    placekb_close,
    remove_store(Db).

test(create_not_boolean, [throws(error(type_error(boolean, yes), _))]) :-
    placekb_open('/tmp/never.db', [create(yes)]).

test(missing_directory) :-
    catch(placekb_open('/nonexistent/dir/x.db', [create(true)]), E, true),
    assertion(E = error(existence_error(placekb_store, '/nonexistent/dir/x.db'), _)),
    message_line(E, S),
    assertion(sub_string(S, _, _, _, "no directory '/nonexistent/dir'")).

test(directory_as_store) :-
    temp_dir(Dir),
    catch(placekb_open(Dir), E, true),
    delete_directory(Dir),
    assertion(E = error(domain_error(placekb_store_file, Dir), _)),
    message_line(E, S),
    assertion(sub_atom(S, _, _, _, Dir)),
    assertion(sub_string(S, _, _, _, "is a directory")),
    assertion(\+ sub_string(S, _, _, _, "disk I/O")),
    readable(E, "placekb_open/2: ").

test(not_a_database) :-
    temp_store(Db),
    setup_call_cleanup(open(Db, write, Out), format(Out, "my notes~n", []), close(Out)),
    forall(member(Opts, [[], [read_only(true)]]),
           ( catch(placekb_open(Db, Opts), E, true),
             assertion(E = error(placekb_error(_), context(placekb:placekb_open/2, _))),
             message_line(E, S),
             assertion(sub_atom(S, _, _, _, Db)),
             assertion(sub_string(S, _, _, _, "file is not a database")),
             readable(E, "placekb_open/2: ") )),
    read_file_to_string(Db, Text, []),
    assertion(Text == "my notes\n"),
    delete_file(Db).

:- end_tests(store_open).

% ---- errors: the predicate called, and a readable line -----------------------------------

setup_errors :-
    open_synthetic_store(Db, e1, 4, 10),
    nb_setval(store_open_test_db, Db).

cleanup_errors :-
    placekb_close,
    nb_getval(store_open_test_db, Db),
    remove_store(Db).

:- begin_tests(error_messages, [setup(setup_errors), cleanup(cleanup_errors)]).

test(placekb_error_prints) :-
    E = error(placekb_error("ambiguous human: choose one of A, B"),
              context(placekb:placement_costmap/3, "ambiguous human: choose one of A, B")),
    message_line(E, S),
    assertion(S == "placement_costmap/3: ambiguous human: choose one of A, B").

test(placekb_error_without_context_prints) :-
    message_line(error(placekb_error("it broke"), _), S),
    assertion(S == "placekb: it broke").

% Errors raised in C++ (placekb::Error) behind a Prolog wrapper name the wrapper.
test(ingest_error_names_placekb_ingest) :-
    catch(placekb_ingest('/nonexistent/logs', []), E, true),
    assertion(E = error(_, context(placekb:placekb_ingest/2, _))),
    readable(E, "placekb_ingest/2: ").

test(read_only_ingest_names_file) :-
    nb_getval(store_open_test_db, Db),
    placekb_current(H),
    placekb_open(Db, [read_only(true), handle(RO)]),
    catch(placekb_ingest('/nonexistent/logs', []), E, true),
    catch(placekb_learn([]), E2, true),
    placekb_close(RO),
    placekb_use(H),
    assertion(E = error(permission_error(modify, placekb_store, RO),
                        context(placekb:placekb_ingest/2, _))),
    message_line(E, S),
    assertion(sub_atom(S, _, _, _, Db)),
    readable(E, "placekb_ingest/2: "),
    assertion(E2 = error(permission_error(modify, placekb_store, RO),
                         context(placekb:placekb_learn/1, _))).

test(store_property_names_itself) :-
    catch(placekb_store_property(foo, _), E, true),
    assertion(E = error(type_error(placekb_store, foo),
                        context(placekb:placekb_store_property/2, _))).

test(no_learned_models) :-
    catch(placement_costmap(cup, [], _), E, true),
    assertion(E = error(existence_error(_, _), context(placekb:placement_costmap/3, _))),
    message_line(E, S),
    assertion(sub_string(S, 0, _, _, "placement_costmap/3: no learned models")),
    readable(E, "placement_costmap/3: ").

test(unknown_episode_and_actor) :-
    catch(actor_pose(nope, 'Obj_1', 1.0, _), E1, true),
    readable(E1, "actor_pose/4: no episode nope"),
    catch(actor_pose(e1, 'Ghost_1', 1.0, _), E2, true),
    readable(E2, "actor_pose/4: no actor 'Ghost_1'").

test(no_current_store) :-
    placekb_current(H),
    placekb_close,
    catch(ep_inst(_), E, true),
    placekb_use_or_reopen(H),
    readable(E, "ep_inst/1: no placekb store is open").

test(memory_refused) :-
    catch(placekb_open(':memory:'), E, true),
    readable(E, "placekb_open/2: ':memory:' cannot be a placekb store").

% Every error that the calls below raise prints without "Unknown".
test(all_readable) :-
    forall(member(G, [ ep_inst(42), u_occurs(_, _, foo, _), actor_traj(e1, 'Obj_1', 0, 1, 0, _),
                       placement_costmap(spoon, [role(middle)], _),
                       placement_costmap(spoon, [placed(foo)], _),
                       placekb_learn([criterion(best)]), costmap_samples(costmap([], none), -1, _),
                       placekb_open('/tmp/never.db', foo) ]),
           ( catch(G, E, true),
             assertion(nonvar(E)),
             message_line(E, S),
             assertion(\+ sub_string(S, _, _, _, "Unknown")) )).

:- end_tests(error_messages).

placekb_use_or_reopen(_) :-
    nb_getval(store_open_test_db, Db),
    placekb_open(Db).
