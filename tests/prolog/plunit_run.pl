% Runs the plunit file loaded with it (tests/CMakeLists.txt) and exits 1 when a test
% failed or anything printed an error. plunit 9.0.4's run_tests/0 succeeds when a unit's
% setup raises (it prints "error in setup" and runs none of the unit's tests), so a
% broken fixture would otherwise pass.
:- dynamic error_printed/0.

:- multifile user:message_hook/3.
user:message_hook(_, error, _) :-
    ( error_printed -> true ; assertz(error_printed) ),
    fail.

plunit_main :-
    load_test_files([]),
    (   run_tests
    ->  true
    ;   halt(1)
    ),
    (   error_printed
    ->  format(user_error, "plunit: an error was printed above; failing~n", []),
        halt(1)
    ;   halt(0)
    ).
