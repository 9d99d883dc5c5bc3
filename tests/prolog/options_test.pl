% Every option list of library(placekb) is checked (SPEC §11, issue 22 item 6): an
% unknown option raises error(domain_error(placekb_option, O), context(placekb:N/A, _))
% with N/A the predicate called, for every predicate that takes options, and its message
% lists the options that predicate takes. Before, only costmap_sample/3 and
% costmap_samples/4 checked; the others ignored a misspelt option (place([...]) for
% placed([...]) answered the empty-table costmap). On a synthetic store: the options are
% checked before anything else is looked at, so no learned model is needed.
:- use_module(library(plunit)).
:- use_module(library(lists)).
:- use_module(library(placekb)).
:- use_module(placekb_test_util).

setup :-
    open_synthetic_store(Db, o1, 4, 20),
    nb_setval(options_test_db, Db).

cleanup :-
    placekb_close,
    nb_getval(options_test_db, Db),
    remove_store(Db).

% option_case(Goal, Predicate, Culprit): Goal passes the unknown option Culprit.
option_case(placement_costmap(spoon, [place([placed(bowl, -0.75, 1.06)])], _),
            placement_costmap/3, place([placed(bowl, -0.75, 1.06)])).
option_case(placement_costmap(spoon, [grid(false), weight(uniform)], _),
            placement_costmap/3, weight(uniform)).
option_case(placement_costmap(spoon, [place = []], _),      % the Name = Value form
            placement_costmap/3, place = []).
option_case(symbolic_location(spoon, [placed([])], _),     % a costmap option, not its own
            symbolic_location/3, placed([])).
option_case(costmap_sample(costmap([], none), [sprad(0.5)], _),
            costmap_sample/3, sprad(0.5)).
option_case(costmap_samples(costmap([], none), 3, [seed(1)], _),
            costmap_samples/4, seed(1)).
option_case(placekb_learn([max_component(3)]),
            placekb_learn/1, max_component(3)).
option_case(placekb_ingest('/nonexistent/placekb_options_test', [kitchn('K')]),
            placekb_ingest/2, kitchn('K')).
option_case(placekb_open('/nonexistent/placekb_options_test.db', [readonly(true)]),
            placekb_open/2, readonly(true)).
option_case(placement_order([kitchen('KITCHEN'), object([bowl])], _),
            placement_order/2, object([bowl])).

:- begin_tests(options, [setup(setup), cleanup(cleanup)]).

test(unknown_option_raises_in_the_predicate_called, [forall(option_case(G, PI, O))]) :-
    catch(G, E, true),
    assertion(nonvar(E)),
    E = error(Formal, Context),
    assertion(Formal =@= domain_error(placekb_option, O)),
    assertion(Context = context(placekb:PI, _)),
    Context = context(_, Msg),
    assertion(string(Msg)),
    assertion(sub_string(Msg, _, _, _, "unknown option")).

% The message names the options the predicate takes, and print_message/2 prints it as one
% line naming the predicate.
test(message_lists_the_options) :-
    catch(placement_costmap(spoon, [place([])], _), E, true),
    E = error(_, context(_, Msg)),
    assertion(sub_string(Msg, _, _, _, "unknown option place")),
    forall(member(O, ["kitchen", "placed", "weights", "model", "resolved", "ignored"]),
           assertion(sub_string(Msg, _, _, _, O))),
    message_text(E, Text),
    assertion(sub_string(Text, 0, _, _, "placement_costmap/3: unknown option place")).

test(learn_message_lists_include_outside) :-
    catch(placekb_learn([include_outsides(true)]), error(_, context(_, Msg)), true),
    assertion(sub_string(Msg, _, _, _, "include_outside")).

% include_outside(Bool) is one of placekb_learn/1's options (SPEC §11), type-checked.
test(learn_include_outside_is_an_option, [error(type_error(boolean, yes), context(placekb:placekb_learn/1, _))]) :-
    placekb_learn([include_outside(yes)]).

:- end_tests(options).

message_text(E, Text) :-
    message_lines(E, Lines),
    with_output_to(string(Text), print_message_lines(current_output, '', Lines)).

message_lines(E, Lines) :-
    phrase(prolog:message(E), Lines).
