:- module(placekb,
          [ placekb_open/1,             % +File
            placekb_open/2,             % +File, +Options
            placekb_close/0,
            placekb_close/1,            % +Handle
            placekb_current/1,          % -Handle
            placekb_use/1,              % +Handle
            placekb_store_property/2,   % +Handle, ?Property
            placekb_ingest/2,           % +PathOrList, +Options
            placekb_statistics/1,       % ?Statistic
            % KnowRob / knowrob_robcog compatible
            ep_inst/1,                  % ?Episode
            ep_start_end_time/3,        % ?Episode, ?Start, ?End
            u_occurs/4,                 % ?Episode, ?Event, ?Start, ?End
            u_occurs/5,                 % ?Episode, ?Event, ?Type, ?Start, ?End
            event_type/2,               % ?Event, ?Type
            obj_type/2,                 % ?Instance, ?Type
            acted_on/2,                 % ?Event, ?ObjectType
            object_acted_on/2,          % ?Event, ?Object
            performed_by/2,             % ?Event, ?Agent
            in_contact/3,               % ?Event, ?A, ?B
            supported_by/4,             % ?Object, ?Surface, ?Start, ?End
            actor_pose/4,               % +Episode, +Actor, +Time, -Pose
            actor_traj/6,               % +Episode, +Actor, +Start, +End, +DT, -Poses
            % placements and learned knowledge
            placement/6,                % ?Episode, ?Object, ?Type, -Storage, -Destination, ?Arm
            placekb_learn/1,            % +Options
            placement_component/7,      % ?Key, ?Role, ?Index, ?Weight, ?Mean, ?Cov, ?Yaw
            placement_relation/5,       % ?Key, ?TypeA, ?CompA, ?TypeB, ?CompB
            symbolic_location/3,        % +Type, +Options, -Location
            placement_costmap/3,        % +Type, +Options, -Costmap
            costmap_sample/2,           % +Costmap, -Pose
            costmap_samples/3,          % +Costmap, +N, -Poses
            costmap_value/4,            % +Costmap, +X, +Y, -Value
            costmap_seed/1              % +Seed
          ]).
:- use_module(library(lists)).
:- use_module(library(apply)).

/** <module> placekb: VR demonstrations as a KnowRob-style knowledge base

This library answers the queries that KnowRob and knowrob_robcog answered for the
placement thesis, from a placekb store (one SQLite file), without ROS or MongoDB.

Loading from a build tree:

    swipl -p library=SRC/prolog -p foreign=BUILD/lib
    ?- use_module(library(placekb)).
    ?- placekb_open('placekb.db'),
       u_occurs(E, Ev, S, T), event_type(Ev, knowrob:'GraspingSomething'),
       acted_on(Ev, knowrob:'Bowl').

As a pack: `pack.pl` at the repository root declares the pack.
`?- pack_install('/path/to/placekb').` builds it with CMake and installs
placekb4pl.so into the pack's `lib/<arch>/` (prolog/CMakeLists.txt). Without
installing, copy `BUILD/lib/placekb4pl.so` to `lib/<arch>/` in the checkout
(`swipl --dump-runtime-variables` prints PLARCH) and attach it with
`?- attach_packs('/path/to/parent-of-checkout', []).`

Conventions:

  - Episodes are atoms holding the episode's name (`u_0`); events and entities are
    atoms holding their log names (`'GraspingSomething_n58J'`, `'Bowl_2Ngr'`).
  - Type arguments are *accepted* as `'GraspingSomething'`, `knowrob:'GraspingSomething'`
    (any prefix), `'knowrob:GraspingSomething'` or the full IRI
    `'http://knowrob.org/kb/knowrob.owl#GraspingSomething'`. Types are *returned* as
    the local name atom, `'GraspingSomething'`. A bound argument is matched in SQL
    and is not unified again, so `event_type(Ev, knowrob:'GraspingSomething')` works.
  - Type names and aliases. The *placement* predicates (placement/6,
    placement_component/7, placement_relation/5, symbolic_location/3,
    placement_costmap/3) resolve CRAM aliases through the
    store's alias table (`bowl`, `BOWL` -> 'BowlLarge'; `placekb alias list`), as
    CRAM's costmap client expects. The *KnowRob* predicates (ep_inst/1 ... actor_traj/6:
    event_type/2, obj_type/2, acted_on/2, ...) keep KnowRob's naming and match the
    logged class names only, so `obj_type(O, bowl)` finds nothing while
    `placement(_, _, bowl, _, _, _)` finds the BowlLarge placements: that is expected.
    Where an alias stands for several VR types (cup -> Cup, GlassRound, GlassTall), the
    queries use the one with a model under the key that was fitted on the most
    placements; option resolved(T) of symbolic_location/3 and placement_costmap/3 says
    which.
  - Times are floats in seconds. A missing value (an event without end time, a
    placement without surface or pose, CSV rows without episode or object) is the
    atom `'NIL'`, the thesis CSV's convention.
  - Nondeterministic predicates push their bound arguments into SQL, enumerate rows
    lazily and free their statement when exhausted or cut.
  - All predicates use the *current store* (placekb_open/1,2 sets it). Without one
    they raise existence_error(placekb_store, current).
  - Errors are ISO-style: type_error/2, domain_error/2, existence_error/2,
    permission_error/3, or error(placekb_error(Message), _). The context is
    context(placekb:Name/Arity, Message), Name/Arity the predicate called (e.g.
    placekb_ingest/2). print_message/2 prints them as one line (prolog:message//1 below).
  - Options are lists of Name(Value) (or Name = Value), read by the foreign side the
    way library(option) reads them: the first occurrence of an option wins, options of
    other names are ignored. An element that is no option raises
    type_error(option, Element); a partial or cyclic list type_error(list, List).
  - Each Prolog thread reads through its own SQLite connection to the current store,
    opened on first use, so threads query in parallel.
*/

:- use_foreign_library(foreign(placekb4pl)).

%!  placekb_learn(+Options) is det.
%
%   Fits the placement models of the current store (SPEC §4), refitting only the models
%   whose input changed. Options: criterion(silhouette|bic), max_components(N) (1..1000),
%   min_samples(N) (>= 1), seed(S) (0..2^64-1), frame(map|surface) (storage models are
%   always learned in the map frame), storage_components(N) (0..1000), force(Bool),
%   replace(Bool), report(-learn_report(Refit, Reused, Removed)).
%
%   replace(Bool) (default false): models whose type no longer has min_samples usable
%   placements are removed only with replace(true); without it the call raises
%   error(placekb_error(Msg), _) naming the models it would remove, and changes nothing
%   (SPEC §11). Refitting a model from changed placements is not a replacement.
%   An integer option outside its range raises domain_error(between(Lo, Hi), N).

%!  placement_component(?Key, ?Role, ?Index, ?Weight, ?Mean, ?Cov, ?Yaw) is nondet.
%
%   A learned component: Key = key(Kitchen, Human, Context, Table, Type) (Type may be an
%   alias), Role = storage or destination, Mean = mean(X,Y), Cov = cov(XX,XY,YY),
%   Yaw = yaw(Mu, Kappa). Weights of one model sum to 1.

%!  placement_relation(?Key, ?TypeA, ?CompA, ?TypeB, ?CompB) is nondet.
%
%   Destination component CompA of TypeA relates to the component CompB of TypeB with
%   the nearest mean ("A i <-> B j"). Key is key(Kitchen, Human, Context, Table, TypeA);
%   key(Kitchen, Human, Context, Table) is accepted too.

%!  placement_costmap(+Type, +Options, -Costmap) is det.
%
%   The SPEC §5 placement query for Type (a VR type such as 'SpoonSoup', an alias such
%   as spoon, or knowrob:'SpoonSoup'; aliases resolve as the module documentation says).
%   Costmap is costmap(Components, Grid) with
%   Components = [component(I, W, mean(X,Y), cov(XX,XY,YY), yaw(Mu,Kappa)), ...] (I is
%   the model's component index, W renormalised over the list) and
%   Grid = grid(OriginX, OriginY, Resolution, Cols, Rows, RowLists): RowLists is a list
%   of Rows rows of Cols floats, row 0 = lowest y, origin = corner of cell (0,0), max 1.
%   Grid is `none` with grid(false) and for the empty costmap costmap([], none), which
%   means nothing is left (not an error). Options:
%     - kitchen(K), human(H), context(C), table(T): the key; an omitted part defaults to
%       the only stored value, several raise placekb_error listing them.
%     - role(storage|destination) (default destination)
%     - placed([placed(Type, X, Y), ...]): objects already on the table (map frame).
%       Placed types without a model are ignored.
%     - resolution(R) (default 0.01 m), grid(Bool) (default true)
%     - weights(learned|uniform) (default learned)
%     - resolved(-T): T is unified with the VR type the query used (spoon -> 'SpoonSoup'
%       on the thesis data); the Costmap term does not carry it.
%   Errors: existence_error(placekb_type, Type) for an unknown type or one without a
%   model; type_error(placed, P) / type_error(number, X) / type_error(list, L) for a
%   malformed placed list; domain_error(placekb_role, R), domain_error(positive_number,
%   R), domain_error(placekb_weights, W).

%!  symbolic_location(+Type, +Options, -Location) is det.
%
%   The surface Type is put on (destination) or kept in (role(storage)), from the
%   learned model. Type may be an alias (cup). Options kitchen/human/context/table/role
%   and resolved(-T) (the VR type used, e.g. 'GlassRound' for cup) as for
%   placement_costmap/3.

%!  costmap_sample(+Costmap, -Pose) is semidet.
%
%   Pose = pose(X, Y, Yaw): one draw (component by weight, 2-D normal, von Mises yaw)
%   from this thread's sampler (seeded 0 at thread start; see costmap_seed/1). Fails for
%   an empty costmap.

%!  costmap_samples(+Costmap, +N, -Poses) is det.
%
%   N poses as costmap_sample/2 draws them; [] for an empty costmap.

%!  costmap_seed(+Seed) is det.
%
%   Reseeds this thread's sampler: the same seed gives the same poses afterwards. Seed
%   is an integer in 0..2^64-1 (domain_error(between(0, 18446744073709551615), Seed)
%   otherwise).

%!  costmap_value(+Costmap, +X, +Y, -Value) is det.
%
%   The mixture density at (X, Y) scaled like the costmap's grid (divided by its
%   maximum cell's density; capped at 1). With Grid = none the scale is the mixture's
%   highest mode. 0.0 for an empty costmap.


%!  placekb_open(+File) is det.
%!  placekb_open(+File, +Options) is det.
%
%   Opens the store File and makes it the current store. File must exist unless
%   create(true) is given: a mistyped name raises an error instead of making a new,
%   empty store. Opened read-write, an older schema is migrated; opened read-only,
%   nothing is written (SPEC §11). Options:
%
%     - read_only(+Bool)
%       Open without write access (default `false`). Works on a store this process may
%       not write (a read-only file or directory); placekb_ingest/2 and placekb_learn/1
%       then raise permission_error(modify, placekb_store, Handle).
%     - create(+Bool)
%       Create File when it does not exist (default `false`); ignored with
%       read_only(true).
%     - handle(-Handle)
%       Unify Handle with the store's `placekb_store` blob, for placekb_use/1,
%       placekb_close/1 and placekb_store_property/2.
%
%   Errors, each with a message naming File in the context:
%     - existence_error(placekb_store, File): File does not exist (without create(true)),
%       or its directory does not.
%     - domain_error(placekb_store_file, File): File is a directory; `:memory:` is
%       refused too, as every thread has its own connection.
%     - permission_error(open, placekb_store, File): opened read-write, but this process
%       may not write File or its directory (open it with read_only(true)).
%     - placekb_error(Msg): File is no SQLite database, is damaged, or has a newer schema.
%
%   placekb_open/2 is foreign (store4pl.cpp).

placekb_open(File) :-
    placekb_open(File, []).

%!  placekb_close is det.
%
%   Closes the current store. Afterwards queries raise
%   existence_error(placekb_store, current) until a store is opened again.
%   Succeeds when no store is open.

%!  placekb_close(+Handle) is det.
%
%   Closes the store Handle; a closed handle raises existence_error when it is used.

%!  placekb_current(-Handle) is det.
%
%   Handle is the current store; existence_error when there is none.

%!  placekb_use(+Handle) is det.
%
%   Makes the open store Handle the current store.

%!  placekb_store_property(+Handle, ?Property) is nondet.
%
%   Property is one of path(File), read_only(Bool), open(Bool).

placekb_store_property(Handle, Property) :-
    '$placekb_store_info'(Handle, Path, ReadOnly, Open),
    member_or_check(Property, [path(Path), read_only(ReadOnly), open(Open)]).

% Deterministic for a bound property name.
member_or_check(X, List) :-
    (   nonvar(X)
    ->  memberchk(X, List)
    ;   member(X, List)
    ).

%!  placekb_statistics(?Statistic) is nondet.
%
%   Debug counters: open_cursors(N) (cursors of suspended nondeterministic queries, in
%   all threads), statements(N) (prepared statements on this thread's connection,
%   including pooled ones), pooled_statements(N), sqlite_memory(Bytes) (SQLite's
%   allocations) and rss(Bytes) (the process's resident set: swipl may use tcmalloc,
%   so malloc statistics are not available).

placekb_statistics(Statistic) :-
    '$placekb_statistics'(Cursors, Statements, Pooled, SqliteMemory, Rss),
    member_or_check(Statistic, [ open_cursors(Cursors),
                                 statements(Statements),
                                 pooled_statements(Pooled),
                                 sqlite_memory(SqliteMemory),
                                 rss(Rss)
                               ]).

%!  placekb_ingest(+PathOrList, +Options) is det.
%
%   Ingests RobCoG logs (files or directories) into the current store, then extracts
%   the placements of the new episodes. Options:
%
%     - kitchen(K), human(H), context(C), table(T)
%       Key values for logs that name none (defaults KITCHEN, UNKNOWN, UNKNOWN, UNKNOWN).
%     - replace(Bool)
%       Replace an episode whose content changed (default false: an error).
%     - keep_going(Bool)
%       Report and skip bad episodes (default false: the first one raises an error).
%     - report(-Report)
%       Report is a list of episode(Name, Status, Events, Samples), Status one of
%       `added`, `unchanged`, `replaced` or failed(Message).
%
%   Failed episodes under keep_going(true) are also printed as warnings.

placekb_ingest(PathOrList, Options) :-
    '$placekb_ingest'(PathOrList, Options, Report),   % ingest4pl.cpp
    forall(member(episode(Name, failed(Msg), _, _), Report),
           print_message(warning, format("placekb: episode ~w skipped: ~w", [Name, Msg]))).

%!  ep_inst(?Episode) is nondet.
%
%   Episode is the name of a stored episode, in ingest order.

%!  ep_start_end_time(?Episode, ?Start, ?End) is nondet.
%
%   Start and End of Episode: the logged ones, else the extent of its events.

%!  u_occurs(?Episode, ?Event, ?Start, ?End) is nondet.
%!  u_occurs(?Episode, ?Event, ?Type, ?Start, ?End) is nondet.
%
%   Event of Episode occurs from Start to End (seconds), in (episode, start) order.

%!  event_type(?Event, ?Type) is nondet.
%
%   Event is of Type (local name, e.g. 'GraspingSomething').

%!  obj_type(?Instance, ?Type) is nondet.
%
%   Instance (an entity or an event) is of Type: entities first, then events. Type is a
%   logged class (KnowRob's naming): aliases do not apply, so obj_type(O, bowl) fails
%   where placement/6 and the costmap predicates take bowl for 'BowlLarge'.

%!  acted_on(?Event, ?ObjectType) is nondet.
%
%   As in knowrob_robcog: the object Event acts on (objectActedOn) is of ObjectType.

%!  object_acted_on(?Event, ?Object) is nondet.
%!  performed_by(?Event, ?Agent) is nondet.

%!  in_contact(?Event, ?A, ?B) is nondet.
%
%   A and B are in contact during Event (inContact); symmetric, so each pair appears
%   in both orders.

%!  supported_by(?Object, ?Surface, ?Start, ?End) is nondet.
%
%   Object rests on Surface from Start to End (a SupportedBySituation).

%!  actor_pose(+Episode, +Actor, +Time, -Pose) is semidet.
%
%   Pose = [X,Y,Z,QX,QY,QZ,QW] is the latest pose sample of Actor at or before Time.
%   Fails when Actor has no sample by Time; existence_error(episode, Episode) or
%   existence_error(actor, Actor) for unknown names.

%!  actor_traj(+Episode, +Actor, +Start, +End, +DT, -Poses) is det.
%
%   Poses is a list of pose(T, [X,Y,Z,QX,QY,QZ,QW]) for T = Start, Start+DT, ... =< End,
%   each the pose at T in the sense of actor_pose/4; times before Actor's first sample
%   are left out. domain_error(positive_number, DT) unless DT > 0.

%!  placement(?Episode, ?Object, ?Type, -Storage, -Destination, ?Arm) is nondet.
%
%   One extracted (or CSV-imported) placement: Storage = storage(Surface, X, Y, Yaw),
%   Destination = destination(Surface, X, Y, Yaw) in the map frame, Arm is 'LEFT' or
%   'RIGHT'. Missing values are 'NIL'. Type may be a VR type or an alias (bowl); unlike
%   obj_type/2, which keeps KnowRob's naming (the logged classes only).

%!  '$placekb_cli_main' is det.
%
%   Driver of `placekb query 'GOAL'`: argv ends in DbFile, Goal and MaxSolutions (0 =
%   all). Prints each solution's bindings as `Var = Value` lines, solutions separated
%   by blank lines, `true` for a solution without bindings, or `false`; halts with 0
%   on success, 1 on failure or error.

'$placekb_cli_main' :-
    current_prolog_flag(argv, Argv),
    append(_, [Db, GoalText, MaxText], Argv),
    !,
    atom_number(MaxText, Max),
    catch(cli_run(Db, GoalText, Max, Status), E,
          ( print_message(error, E), Status = 1 )),
    halt(Status).
'$placekb_cli_main' :-
    format(user_error, "usage: placekb query GOAL~n", []),
    halt(2).

cli_run(Db, GoalText, Max, Status) :-
    cli_open(Db),
    term_string(Goal, GoalText, [variable_names(Bindings)]),
    nb_setval(placekb_cli_count, 0),
    forall(limited(Max, user:Goal),
           print_solution(Bindings)),
    nb_getval(placekb_cli_count, N),
    (   N =:= 0
    ->  format("false~n"), Status = 1
    ;   Status = 0
    ).

% `placekb query` opens the store read-write, or read-only when this process may not
% write it (a query only reads, mostly); a missing store is an error (SPEC §11).
cli_open(Db) :-
    catch(placekb_open(Db),
          error(permission_error(open, placekb_store, _), _),
          placekb_open(Db, [read_only(true)])).

limited(0, Goal) :- !, call(Goal).
limited(Max, Goal) :- limit(Max, Goal).

print_solution(Bindings) :-
    nb_getval(placekb_cli_count, N0),
    N is N0 + 1,
    nb_setval(placekb_cli_count, N),
    (   N > 1 -> nl ; true ),
    exclude(anonymous, Bindings, Named),
    (   Named == []
    ->  format("true~n")
    ;   forall(member(Name = Value, Named),
               format("~w = ~q~n", [Name, Value]))
    ).

anonymous(Name = _) :- sub_atom(Name, 0, _, _, '_').


                 /*******************************
                 *           MESSAGES           *
                 *******************************/

:- multifile prolog:message//1.

%   print_message/2 of placekb's errors: one line, naming the predicate called and
%   what went wrong. Errors with a message in their context (every error raised from
%   C++, each naming its file, type or key) print that message; the others get theirs
%   here. ISO errors about argument types and domains keep SWI-Prolog's wording.

prolog:message(error(Formal, context(Context, Msg))) -->
    { placekb_context(Context, Prefix) },
    placekb_message(Formal, Msg, Prefix).
prolog:message(error(placekb_error(Msg), Context)) -->
    { \+ placekb_context_of(Context) },
    [ 'placekb: ~w'-[Msg] ].

placekb_context_of(context(Context, _)) :-
    placekb_context(Context, _).

% The `Name/Arity: ' prefix of an error raised by a placekb predicate.
placekb_context(placekb:Name/Arity, '~q/~w: '-[Name, Arity]) :-
    atom(Name),
    integer(Arity).

placekb_message(placekb_error(Msg), _, Prefix) -->
    !,
    [ Prefix, '~w'-[Msg] ].
placekb_message(Formal, Msg, Prefix) -->
    { placekb_formal(Formal),
      ( string(Msg) ; atom(Msg), Msg \== '' )
    },
    !,
    [ Prefix, '~w'-[Msg] ].
placekb_message(existence_error(placekb_store, current), _, Prefix) -->
    !,
    [ Prefix, 'no placekb store is open (placekb_open/1,2 opens one)' ].
placekb_message(existence_error(placekb_store, Handle), _, Prefix) -->
    !,
    [ Prefix, 'the placekb store ~p is closed'-[Handle] ].
placekb_message(existence_error(episode, Episode), _, Prefix) -->
    !,
    [ Prefix, 'no episode ~q in the current store'-[Episode] ].
placekb_message(existence_error(actor, Actor), _, Prefix) -->
    !,
    [ Prefix, 'no actor ~q in that episode'-[Actor] ].
placekb_message(domain_error(placekb_store_file, File), _, Prefix) -->
    !,
    [ Prefix, '~q cannot be a placekb store: give a file name (each thread opens \c
               its own connection, so an in-memory database would be empty in the others)'-[File] ].
placekb_message(permission_error(Action, placekb_store, Culprit), _, Prefix) -->
    !,
    [ Prefix, 'no permission to ~w the placekb store ~p'-[Action, Culprit] ].

% The formal terms placekb raises with a message.
placekb_formal(existence_error(_, _)).
placekb_formal(domain_error(_, _)).
placekb_formal(type_error(_, _)).
placekb_formal(permission_error(_, _, _)).
