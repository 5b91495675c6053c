;; The table-top manipulation domain of apf: the axiomatic state of the Axiomatic Particle Filter.
;;
;; A scene is a problem of this domain. Its facts form a scene graph: every item has exactly one
;; parent, given by `on` (resting on the table or on a solid item), `in` (resting inside a
;; container) or `has` (held by a robot's hand). `clear` says nothing rests on or in an item;
;; `handempty` says a hand holds nothing; both follow from the relations and `apf scene` checks
;; that they agree. `geometry` names an entry of tabletop.geometry.toml. The numeric fluents x, y
;; (metres) and yaw (radians) give each item's pose in its parent's support frame: the centre of
;; the surface it rests on (the parent's top, or a container's inner floor), axes as the parent's.
;; No action reads them: poses matter to perception, not to the symbolic plan, so
;; `apf scene PROBLEM --symbolic` drops them for planners without numbers.
;;
;; A `thing` is the table or an item. The domain uses no `(either ...)` type, so readers without
;; it (Unified Planning's) take it: `on`'s parent is typed `thing`, and that it is the table or
;; a solid, never a container (items go `in` one), is checked by `apf scene` and kept by every
;; action (place-on takes a solid). docs/unified-planning.md says more.
(define (domain tabletop)
  (:requirements :typing :negative-preconditions :equality :existential-preconditions
                 :conditional-effects :numeric-fluents)
  (:types
    robot shape thing - object
    table item - thing
    solid container - item)
  (:predicates
    (on ?x - item ?y - thing)
    (in ?x - item ?c - container)
    (has ?r - robot ?x - item)
    (clear ?x - item)
    (handempty ?r - robot)
    (geometry ?x - thing ?g - shape))
  (:functions
    (x ?o - item)
    (y ?o - item)
    (yaw ?o - item))

  (:action pick-from-table
    :parameters (?r - robot ?x - item ?t - table)
    :precondition (and (handempty ?r) (clear ?x) (on ?x ?t))
    :effect (and (has ?r ?x) (not (on ?x ?t)) (not (handempty ?r))))

  (:action pick-from-object
    :parameters (?r - robot ?x - item ?y - solid)
    :precondition (and (handempty ?r) (clear ?x) (on ?x ?y))
    :effect (and (has ?r ?x) (not (on ?x ?y)) (not (handempty ?r)) (clear ?y)))

  ;; A container may hold several items; it becomes clear with the last one taken out.
  (:action pick-from-container
    :parameters (?r - robot ?x - item ?c - container)
    :precondition (and (handempty ?r) (clear ?x) (in ?x ?c))
    :effect (and (has ?r ?x) (not (in ?x ?c)) (not (handempty ?r))
                 (when (not (exists (?z - item) (and (in ?z ?c) (not (= ?z ?x)))))
                       (clear ?c))))

  (:action place-on-table
    :parameters (?r - robot ?x - item ?t - table)
    :precondition (has ?r ?x)
    :effect (and (on ?x ?t) (handempty ?r) (not (has ?r ?x))))

  (:action place-on
    :parameters (?r - robot ?x - item ?y - solid)
    :precondition (and (has ?r ?x) (clear ?y) (not (= ?x ?y)))
    :effect (and (on ?x ?y) (not (clear ?y)) (handempty ?r) (not (has ?r ?x))))

  (:action place-in
    :parameters (?r - robot ?x - item ?c - container)
    :precondition (and (has ?r ?x) (not (= ?x ?c)))
    :effect (and (in ?x ?c) (not (clear ?c)) (handempty ?r) (not (has ?r ?x)))))
