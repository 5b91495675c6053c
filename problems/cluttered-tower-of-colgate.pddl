;; The paper's cluttered Tower of Colgate (its Fig. 1 and 9): block2 stacked on block1, and the toothpaste box lying in front of the stack, touching block1 and hiding its lower front from the camera. Goal: the toothpaste box between the two blocks.
;; Geometry and sizes: domains/tabletop.geometry.toml. Poses are metres (radians for yaw) in the
;; parent's support frame; the table frame's origin is the centre of the table top, x to the
;; right and y away from the robot, whose head camera looks down from about (0, -0.9, 1.2).
(define (problem cluttered-tower-of-colgate)
  (:domain tabletop)
  (:objects
    table - table
    pr2 - robot
    table-top block-6cm colgate-box - shape
    block1 block2 colgate - solid)
  (:init
    (geometry table table-top)
    (geometry block1 block-6cm) (geometry block2 block-6cm) (geometry colgate colgate-box)
    (on block1 table) (on block2 block1) (on colgate table)
    (clear block2) (clear colgate)
    (handempty pr2)
    (= (x block1) -0.02) (= (y block1) 0.04) (= (yaw block1) 0.0)
    (= (x block2) 0.0) (= (y block2) 0.0) (= (yaw block2) 0.0)
    (= (x colgate) 0.03) (= (y colgate) -0.0125) (= (yaw colgate) 0.0))
  (:goal (and (on block1 table) (on colgate block1) (on block2 colgate))))
