// The clinical record against the real server: a patient's diagnosis, onset date and dominant
// hand; dated clinical scale scores (FMA-UE, ARAT, MAS, BBT) recorded, listed, refused naming
// the field, deleted, and kept from other therapists; of each session who created it, the time it
// ran, its reaches and the therapist's notes; and the progress's dates, modes and healthy band
// (docs/api.md "Patients", "Progress", "Clinical scores", "Sessions").
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';

import { startServer, makeTempDir } from './lib/server.mjs';
import {
  expectJson, expectError, createPatient, createSession, command, waitForState, waitForSettled,
  getSession, sleep,
} from './lib/bead.mjs';

// A UTC calendar day `days` from today, as YYYY-MM-DD.
const utcDay = (days = 0) => new Date(Date.now() + days * 86_400_000).toISOString().slice(0, 10);

describe('clinical record', () => {
  let tmp;
  let server; // the admin
  let ann; // a therapist
  let bob; // another one
  let annId;

  before(async () => {
    tmp = makeTempDir('bead-it-record-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir });
    ann = await server.addUser('ann');
    bob = await server.addUser('bob');
    annId = expectJson(await ann.get('/api/auth/me'), 200, 'GET /api/auth/me').user.id;
  });

  after(async () => {
    if (server) {
      const exit = await server.stop();
      assert.equal(exit.killed, false, `bead serve had to be killed; log:\n${server.logTail()}`);
    }
    tmp?.cleanup();
  });

  // ---- The patient's record fields -----------------------------------------------------------

  test('a patient keeps a diagnosis, an onset date and a dominant hand; defaults "", null, "unknown"', async () => {
    const input = { display_name: 'CR-1', diagnosis: 'Ischaemic stroke, right MCA', onset_date: '2026-09-02', dominant_hand: 'right' };
    const p = await createPatient(ann, input);
    for (const [k, v] of Object.entries(input)) assert.equal(p[k], v, `created patient: ${k}`);
    assert.deepEqual(expectJson(await ann.get(`/api/patients/${p.id}`), 200, 'GET'), p, 'GET returns what POST answered');

    const plain = await createPatient(ann, { display_name: 'CR-2' });
    assert.equal(plain.diagnosis, '', 'diagnosis default');
    assert.equal(plain.onset_date, null, 'onset_date default');
    assert.equal(plain.dominant_hand, 'unknown', 'dominant_hand default');
    const nulled = await createPatient(ann, { display_name: 'CR-3', onset_date: null });
    assert.equal(nulled.onset_date, null, 'onset_date null in POST: not known');

    for (const hand of ['left', 'ambidextrous', 'unknown']) {
      const q = await createPatient(ann, { display_name: `CR-hand-${hand}`, dominant_hand: hand });
      assert.equal(q.dominant_hand, hand);
    }
    const today = await createPatient(ann, { display_name: 'CR-today', onset_date: utcDay(0) });
    assert.equal(today.onset_date, utcDay(0), 'today is a valid onset date');
    const old = await createPatient(ann, { display_name: 'CR-1900', onset_date: '1900-01-01' });
    assert.equal(old.onset_date, '1900-01-01', 'the first day allowed');
    const leap = await createPatient(ann, { display_name: 'CR-leap', onset_date: '2024-02-29' });
    assert.equal(leap.onset_date, '2024-02-29', 'a leap day');
  });

  test('PATCH changes the record fields; onset_date null clears it', async () => {
    const p = await createPatient(ann, { display_name: 'CR-P', diagnosis: 'TBI', onset_date: '2025-11-30', dominant_hand: 'left' });
    let got = expectJson(await ann.request('PATCH', `/api/patients/${p.id}`, {
      json: { diagnosis: 'Haemorrhagic stroke, left', dominant_hand: 'ambidextrous' },
    }), 200, 'PATCH diagnosis, dominant_hand');
    assert.deepEqual(got, { ...p, diagnosis: 'Haemorrhagic stroke, left', dominant_hand: 'ambidextrous' }, 'only those changed');
    got = expectJson(await ann.request('PATCH', `/api/patients/${p.id}`, { json: { onset_date: '2025-12-01' } }), 200, 'PATCH onset_date');
    assert.equal(got.onset_date, '2025-12-01');
    got = expectJson(await ann.request('PATCH', `/api/patients/${p.id}`, { json: { onset_date: null } }), 200, 'PATCH onset_date null');
    assert.equal(got.onset_date, null, 'onset_date null clears it');
    assert.equal(got.diagnosis, 'Haemorrhagic stroke, left', 'the rest kept');
    assert.deepEqual(expectJson(await ann.get(`/api/patients/${p.id}`), 200, 'GET'), got, 'GET shows the change');
    got = expectJson(await ann.request('PATCH', `/api/patients/${p.id}`, { json: { onset_date: '2026-01-10', diagnosis: '' } }), 200, 'PATCH back');
    assert.equal(got.onset_date, '2026-01-10');
    assert.equal(got.diagnosis, '', 'the diagnosis can be emptied');
  });

  test('a bad onset date, dominant hand or diagnosis is refused naming the field, and nothing is stored', async () => {
    const p = await createPatient(ann, { display_name: 'CR-B', diagnosis: 'stroke', onset_date: '2026-03-14', dominant_hand: 'right' });
    const shape = /onset_date must be a date as YYYY-MM-DD \(e\.g\. \d{4}-\d\d-\d\d\), got '/;
    const range = /onset_date must be a date from 1900-01-01 to today \(got /;
    const badDates = [
      ['14/03/2026', shape], ['2026-3-14', shape], ['2026-02-30', shape], ['2025-02-29', shape],
      ['2026-13-01', shape], ['2026-00-10', shape], ['', shape], ['2026-03-1x', shape],
      ['2999-01-01', range], [utcDay(3), range], ['1899-12-31', range],
      [20260314, undefined], [true, undefined], [['2026-03-14'], undefined],
    ];
    const before = expectJson(await ann.get('/api/patients?include_disabled=true'), 200, 'list').patients.length;
    for (const [date, message] of badDates) {
      const what = `onset_date ${JSON.stringify(date)}`;
      const viaPatch = expectError(await ann.request('PATCH', `/api/patients/${p.id}`, { json: { notes: 'changed', onset_date: date } }),
                                   422, 'invalid_field', 'onset_date', `PATCH ${what}`);
      const viaPost = expectError(await ann.post('/api/patients', { display_name: 'CR-never', onset_date: date }),
                                  422, 'invalid_field', 'onset_date', `POST ${what}`);
      if (message) {
        assert.match(viaPatch.message, message, `PATCH ${what}: the message`);
        assert.match(viaPost.message, message, `POST ${what}: the message`);
      }
    }
    const bad = [
      [{ dominant_hand: 'both' }, 'invalid_field', 'dominant_hand'],
      [{ dominant_hand: null }, 'invalid_field', 'dominant_hand'],
      [{ diagnosis: 'd'.repeat(201) }, 'invalid_field', 'diagnosis'],
      [{ diagnosis: 7 }, 'invalid_field', 'diagnosis'],
      [{ diagnosis: null }, 'invalid_field', 'diagnosis'],
    ];
    for (const [body, code, field] of bad) {
      expectError(await ann.request('PATCH', `/api/patients/${p.id}`, { json: { notes: 'changed', ...body } }), 422, code, field,
                  `PATCH ${JSON.stringify(body).slice(0, 60)}`);
      if (body[field] !== null) {
        expectError(await ann.post('/api/patients', { display_name: 'CR-never', ...body }), 422, code, field,
                    `POST ${JSON.stringify(body).slice(0, 60)}`);
      }
    }
    assert.deepEqual(expectJson(await ann.get(`/api/patients/${p.id}`), 200, 'GET'), p, 'no refused PATCH changed anything');
    const after = expectJson(await ann.get('/api/patients?include_disabled=true'), 200, 'list').patients;
    assert.equal(after.length, before, 'no refused POST created a patient');
    assert.ok(!after.some((x) => x.display_name === 'CR-never'));
    const longest = expectJson(await ann.request('PATCH', `/api/patients/${p.id}`, { json: { diagnosis: 'd'.repeat(200) } }), 200, 'diagnosis of 200');
    assert.equal(longest.diagnosis.length, 200);
  });

  // ---- Clinical scores -----------------------------------------------------------------------

  describe('clinical scores', () => {
    let patient;
    const added = {};

    before(async () => {
      patient = await createPatient(ann, { display_name: 'CS-1', affected_side: 'left', dominant_hand: 'right' });
    });

    const scoresOf = async (view, id) => expectJson(await view.get(`/api/patients/${id}/scores`), 200, `GET /api/patients/${id}/scores`);
    const add = async (body, view = ann, id = patient.id) =>
      expectJson(await view.post(`/api/patients/${id}/scores`, body), 201, `POST scores ${JSON.stringify(body)}`);

    test('the scales: FMA-UE, ARAT, MAS with its grades and muscle groups, BBT by hand', async () => {
      const { scales, scores } = await scoresOf(ann, patient.id);
      assert.deepEqual(scores, [], 'a new patient has no scores');
      assert.deepEqual(scales.map((s) => s.id), ['fm_ue', 'arat', 'mas', 'bbt']);
      const by = Object.fromEntries(scales.map((s) => [s.id, s]));
      assert.equal(by.fm_ue.abbreviation, 'FMA-UE');
      assert.deepEqual([by.fm_ue.minimum, by.fm_ue.maximum], [0, 66]);
      assert.deepEqual([by.arat.minimum, by.arat.maximum], [0, 57]);
      assert.deepEqual([by.bbt.minimum, by.bbt.maximum], [0, 150]);
      for (const id of ['fm_ue', 'arat']) {
        assert.ok(!('grades' in by[id]) && !('parts' in by[id]) && !('part_label' in by[id]), `${id}: neither grades nor parts`);
      }
      assert.deepEqual(by.mas.grades, [
        { name: '0', value: 0 }, { name: '1', value: 1 }, { name: '1+', value: 1.5 },
        { name: '2', value: 2 }, { name: '3', value: 3 }, { name: '4', value: 4 },
      ]);
      assert.equal(by.mas.part_label, 'muscle group');
      assert.deepEqual(by.mas.parts.map((p) => p.id), [
        'shoulder_adductors', 'elbow_flexors', 'elbow_extensors', 'wrist_flexors', 'wrist_extensors', 'finger_flexors',
      ]);
      assert.equal(by.bbt.part_label, 'hand');
      assert.deepEqual(by.bbt.parts.map((p) => p.id), ['affected', 'unaffected']);
      assert.ok(!('grades' in by.bbt));
      for (const s of scales) {
        for (const k of ['label', 'abbreviation', 'unit', 'better']) assert.equal(typeof s[k], 'string', `${s.id}.${k}`);
        for (const p of s.parts ?? []) assert.ok(p.label.length > 0, `${s.id}: part ${p.id} has a label`);
      }
    });

    test('scores are recorded, by whom, and listed by date, then as entered', async () => {
      added.fm = await add({ scale: 'fm_ue', assessed_on: '2026-03-01', score: 30, notes: 'baseline' });
      added.arat = await add({ scale: 'arat', assessed_on: '2026-02-01', score: 20 });
      added.mas = await add({ scale: 'mas', assessed_on: '2026-03-01', grade: '1+', part: 'elbow_flexors', notes: 'after stretching' });
      added.bbt = await add({ scale: 'bbt', assessed_on: '2026-01-15', score: 25, part: 'affected' });
      added.fm0 = await add({ scale: 'fm_ue', assessed_on: '2026-01-15', score: 0 });
      added.fmMax = await add({ scale: 'fm_ue', assessed_on: utcDay(0), score: 66 });
      added.mas4 = await add({ scale: 'mas', assessed_on: '2026-01-15', grade: '4', part: 'finger_flexors' });

      const fm = added.fm;
      assert.ok(Number.isInteger(fm.id) && fm.id > 0);
      assert.equal(fm.patient_id, patient.id);
      assert.equal(fm.scale, 'fm_ue');
      assert.equal(fm.assessed_on, '2026-03-01');
      assert.equal(fm.part, null, 'a scale without parts: part null');
      assert.equal(fm.score, 30);
      assert.ok(!('grade' in fm), 'no grade for a scale without grades');
      assert.equal(fm.notes, 'baseline');
      assert.equal(fm.recorded_by, annId, 'recorded by the caller');
      assert.equal(fm.recorded_by_username, 'ann');
      assert.match(fm.created_at, /^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ$/);
      assert.equal(added.arat.notes, '', 'notes default ""');

      assert.equal(added.mas.score, 1.5, 'MAS 1+ is stored as 1.5');
      assert.equal(added.mas.grade, '1+');
      assert.equal(added.mas.part, 'elbow_flexors');
      assert.equal(added.mas4.score, 4);
      assert.equal(added.mas4.grade, '4');
      assert.equal(added.bbt.part, 'affected');
      assert.equal(added.bbt.score, 25);
      assert.ok(!('grade' in added.bbt));

      const byAdmin = await add({ scale: 'arat', assessed_on: '2026-02-01', score: 21 }, server);
      assert.equal(byAdmin.recorded_by_username, 'admin', 'an admin records too');
      added.admin = byAdmin;

      const { scores } = await scoresOf(ann, patient.id);
      const order = [added.bbt, added.fm0, added.mas4, added.arat, byAdmin, added.fm, added.mas, added.fmMax];
      assert.deepEqual(scores.map((s) => s.id), order.map((s) => s.id), 'by assessed_on, then in the order entered');
      assert.deepEqual(scores, order, 'listed as POST answered');
      for (let i = 1; i < scores.length; i++) assert.ok(scores[i - 1].assessed_on <= scores[i].assessed_on);
    });

    test('a bad score is refused naming the field, and nothing is stored', async () => {
      const before = (await scoresOf(ann, patient.id)).scores;
      const day = '2026-04-01';
      const refusals = [
        [{ scale: 'nihss', assessed_on: day, score: 3 }, 'invalid_field', 'scale'],
        [{ scale: 'FM_UE', assessed_on: day, score: 3 }, 'invalid_field', 'scale'],
        [{ assessed_on: day, score: 3 }, 'missing_field', 'scale'],
        [{ scale: 'fm_ue', score: 3 }, 'missing_field', 'assessed_on'],
        [{ scale: 'fm_ue', assessed_on: '01/04/2026', score: 3 }, 'invalid_field', 'assessed_on'],
        [{ scale: 'fm_ue', assessed_on: '2026-02-30', score: 3 }, 'invalid_field', 'assessed_on'],
        [{ scale: 'fm_ue', assessed_on: utcDay(3), score: 3 }, 'invalid_field', 'assessed_on'],
        [{ scale: 'fm_ue', assessed_on: day }, 'missing_field', 'score'],
        [{ scale: 'fm_ue', assessed_on: day, score: 67 }, 'invalid_field', 'score'],
        [{ scale: 'fm_ue', assessed_on: day, score: -1 }, 'invalid_field', 'score'],
        [{ scale: 'fm_ue', assessed_on: day, score: 41.5 }, 'invalid_field', 'score'],
        [{ scale: 'fm_ue', assessed_on: day, score: '30' }, 'invalid_field', 'score'],
        [{ scale: 'arat', assessed_on: day, score: 58 }, 'invalid_field', 'score'],
        [{ scale: 'bbt', assessed_on: day, score: 151, part: 'affected' }, 'invalid_field', 'score'],
        [{ scale: 'fm_ue', assessed_on: day, score: 30, part: 'affected' }, 'unknown_field', 'part'],
        [{ scale: 'fm_ue', assessed_on: day, score: 30, grade: '2' }, 'unknown_field', 'grade'],
        [{ scale: 'mas', assessed_on: day, score: 2, part: 'elbow_flexors' }, 'unknown_field', 'score'],
        [{ scale: 'mas', assessed_on: day, grade: '1+' }, 'missing_field', 'part'],
        [{ scale: 'mas', assessed_on: day, part: 'elbow_flexors' }, 'missing_field', 'grade'],
        [{ scale: 'mas', assessed_on: day, grade: '5', part: 'elbow_flexors' }, 'invalid_field', 'grade'],
        [{ scale: 'mas', assessed_on: day, grade: 1, part: 'elbow_flexors' }, 'invalid_field', 'grade'],
        [{ scale: 'mas', assessed_on: day, grade: '1+', part: 'knee_flexors' }, 'invalid_field', 'part'],
        [{ scale: 'bbt', assessed_on: day, score: 40 }, 'missing_field', 'part'],
        [{ scale: 'bbt', assessed_on: day, score: 40, part: 'left' }, 'invalid_field', 'part'],
        [{ scale: 'arat', assessed_on: day, score: 10, notes: 'n'.repeat(501) }, 'invalid_field', 'notes'],
        [{ scale: 'arat', assessed_on: day, score: 10, rater: 'ann' }, 'unknown_field', 'rater'],
        [{ scale: 'arat', assessed_on: day, score: 10, patient_id: patient.id }, 'unknown_field', 'patient_id'],
      ];
      for (const [body, code, field] of refusals) {
        expectError(await ann.post(`/api/patients/${patient.id}/scores`, body), 422, code, field, `POST scores ${JSON.stringify(body).slice(0, 90)}`);
      }
      const missingPart = expectError(await ann.post(`/api/patients/${patient.id}/scores`, { scale: 'mas', assessed_on: day, grade: '2' }),
                                      422, 'missing_field', 'part', 'MAS without a part');
      assert.match(missingPart.message, /elbow_flexors/, `the message lists the muscle groups: ${missingPart.message}`);
      assert.deepEqual((await scoresOf(ann, patient.id)).scores, before, 'no refused score was stored');
      expectError(await ann.post(`/api/patients/${patient.id}/scores`, { body: 'x' }), 422, 'unknown_field', 'body', 'an unknown key alone');
      expectError(await ann.request('POST', `/api/patients/${patient.id}/scores`, { body: '[1]', headers: { 'Content-Type': 'application/json' } }),
                  400, 'malformed_json', undefined, 'a body that is not an object');
      const longest = await add({ scale: 'arat', assessed_on: day, score: 57, notes: 'n'.repeat(500) });
      assert.equal(longest.notes.length, 500, 'notes of 500 characters');
      expectJson(await ann.request('DELETE', `/api/patients/${patient.id}/scores/${longest.id}`), 200, 'DELETE it again');
    });

    test('an unknown patient has no scores (404)', async () => {
      expectError(await ann.get('/api/patients/987654/scores'), 404, 'not_found', undefined, 'GET scores of an unknown patient');
      expectError(await server.get('/api/patients/987654/scores'), 404, 'not_found', undefined, 'GET scores of an unknown patient (admin)');
      expectError(await server.post('/api/patients/987654/scores', { scale: 'fm_ue', assessed_on: '2026-01-01', score: 3 }),
                  404, 'not_found', undefined, 'POST a score for an unknown patient');
    });

    test('DELETE removes one of the patient\'s scores, and only the patient\'s', async () => {
      const victim = await add({ scale: 'bbt', assessed_on: '2026-04-02', score: 50, part: 'unaffected' });
      const other = await createPatient(ann, { display_name: 'CS-2' });
      const othersScore = await add({ scale: 'fm_ue', assessed_on: '2026-04-02', score: 12 }, ann, other.id);
      const deleted = expectJson(await ann.request('DELETE', `/api/patients/${patient.id}/scores/${victim.id}`), 200, 'DELETE');
      assert.deepEqual(deleted, { id: victim.id, deleted: true });
      const { scores } = await scoresOf(ann, patient.id);
      assert.ok(!scores.some((s) => s.id === victim.id), 'no longer listed');
      assert.ok(scores.some((s) => s.id === added.fm.id), 'the others kept');

      expectError(await ann.request('DELETE', `/api/patients/${patient.id}/scores/${victim.id}`), 404, 'not_found', 'score_id', 'DELETE twice');
      expectError(await ann.request('DELETE', `/api/patients/${patient.id}/scores/${othersScore.id}`), 404, 'not_found', 'score_id',
                  'DELETE another patient\'s score through this patient');
      expectError(await ann.request('DELETE', `/api/patients/${patient.id}/scores/987654`), 404, 'not_found', 'score_id', 'DELETE an unknown score');
      for (const bad of ['abc', '0', '-1']) {
        expectError(await ann.request('DELETE', `/api/patients/${patient.id}/scores/${bad}`), 404, 'not_found', undefined, `DELETE score_id ${bad}`);
      }
      assert.deepEqual((await scoresOf(ann, other.id)).scores, [othersScore], 'the other patient\'s score is still there');
    });

    test('another therapist can neither see, add nor delete the scores (404, as if the patient did not exist)', async () => {
      const before = (await scoresOf(ann, patient.id)).scores;
      expectError(await bob.get(`/api/patients/${patient.id}/scores`), 404, 'not_found', undefined, 'bob: GET scores');
      expectError(await bob.post(`/api/patients/${patient.id}/scores`, { scale: 'fm_ue', assessed_on: '2026-04-03', score: 1 }),
                  404, 'not_found', undefined, 'bob: POST a score');
      expectError(await bob.request('DELETE', `/api/patients/${patient.id}/scores/${added.fm.id}`), 404, 'not_found', undefined, 'bob: DELETE a score');
      assert.deepEqual((await scoresOf(ann, patient.id)).scores, before, 'nothing changed');
      assert.deepEqual((await scoresOf(server, patient.id)).scores, before, 'an admin sees them');
      // bob's own patient is his: his scores there are his to keep.
      const his = await createPatient(bob, { display_name: 'CS-bob' });
      const s = await add({ scale: 'arat', assessed_on: '2026-04-03', score: 5 }, bob, his.id);
      assert.equal(s.recorded_by_username, 'bob');
      expectError(await ann.get(`/api/patients/${his.id}/scores`), 404, 'not_found', undefined, 'ann: GET bob\'s patient\'s scores');
      expectError(await ann.request('DELETE', `/api/patients/${his.id}/scores/${s.id}`), 404, 'not_found', undefined, 'ann: DELETE bob\'s');
    });

    test('every request on the scores is in the audit log', async () => {
      const wanted = ['GET /api/patients/{id}/scores', 'POST /api/patients/{id}/scores', 'DELETE /api/patients/{id}/scores/{score_id}'];
      const isBobsRefusal = (e) => e.username === 'bob' && e.action === 'POST /api/patients/{id}/scores' && e.status === 404;
      // The audit log is written by a thread of its own: give it a moment.
      let entries = [];
      for (let i = 0; i < 40; i++) {
        entries = expectJson(await server.get('/api/audit?limit=1000'), 200, 'GET /api/audit').entries;
        const actions = new Set(entries.map((e) => e.action));
        if (wanted.every((a) => actions.has(a)) && entries.some(isBobsRefusal)) break;
        await sleep(50);
      }
      const actions = new Set(entries.map((e) => e.action));
      for (const a of wanted) {
        assert.ok(actions.has(a), `the audit log has "${a}": ${[...actions].filter((x) => x.includes('scores')).join(', ')}`);
      }
      assert.ok(entries.some(isBobsRefusal), 'bob\'s refused POST is audited with its 404');
    });
  });

  // ---- Sessions: who, how long, reaches, notes ----------------------------------------------

  describe('sessions', () => {
    let patient;
    let done; // a fast session run to completion, settled

    before(async () => {
      patient = await createPatient(ann, { display_name: 'CS-S', affected_side: 'right' });
    });

    test('a session records who created it; before it runs it has no active time and no reaches', async () => {
      const s = await createSession(ann, patient.id);
      assert.equal(s.created_by, annId);
      assert.equal(s.created_by_username, 'ann');
      assert.equal(s.active_s, null, 'active_s null before the session runs');
      assert.equal(s.notes, '');
      assert.equal(s.reaches_done, 0);
      assert.equal(s.reaches_reached, 0);
      assert.equal(s.mean_assistance_ratio, null);
      const got = await getSession(ann, s.id);
      for (const k of ['created_by', 'created_by_username', 'active_s', 'notes', 'reaches_done', 'reaches_reached', 'mean_assistance_ratio']) {
        assert.deepEqual(got[k], s[k], `GET: ${k} as POST answered`);
      }
      const byAdmin = await createSession(server, patient.id);
      assert.equal(byAdmin.created_by_username, 'admin');
      assert.equal(typeof byAdmin.created_by, 'number');
      assert.notEqual(byAdmin.created_by, annId);
    });

    test('after a fast session completes: its active time, its reaches done and reached, the robot\'s share', async () => {
      const s = await createSession(ann, patient.id);
      await command(ann, s.id, 'start');
      await waitForState(ann, s.id, 'completed', 60_000);
      done = await waitForSettled(ann, s.id);
      assert.equal(typeof done.active_s, 'number', `active_s once ended: ${JSON.stringify(done.active_s)}`);
      assert.ok(done.active_s > 0, `active_s > 0: ${done.active_s}`);
      assert.ok(done.active_s <= done.t_s + 1e-9, `active_s (${done.active_s}) <= t_s (${done.t_s}): no pauses, at most session time`);
      assert.ok(done.active_s > 0.5 * done.duration_s, `active_s ${done.active_s} of a ${done.duration_s} s plan without pauses`);

      const trials = expectJson(await ann.get(`/api/sessions/${s.id}/trials`), 200, 'GET trials').trials;
      const reaches = trials.filter((t) => !t.is_return && t.outcome !== 'aborted');
      const outbound = done.movements.filter((m) => !m.is_return).length;
      assert.ok(done.reaches_done > 0, `reaches_done > 0: ${done.reaches_done}`);
      assert.equal(done.reaches_done, reaches.length, 'reaches_done: the stored movement trials, returns left out');
      assert.equal(done.reaches_done, outbound, 'a completed session did every outbound movement');
      assert.ok(done.reaches_reached <= done.reaches_done, `reaches_reached ${done.reaches_reached} <= reaches_done ${done.reaches_done}`);
      assert.equal(done.reaches_reached, reaches.filter((t) => ['reached', 'caught'].includes(t.outcome)).length);
      const ratios = reaches.map((t) => t.metrics.assistance_ratio).filter((r) => typeof r === 'number');
      if (ratios.length === 0) {
        assert.equal(done.mean_assistance_ratio, null);
      } else {
        const mean = ratios.reduce((a, b) => a + b, 0) / ratios.length;
        assert.ok(Math.abs(done.mean_assistance_ratio - mean) < 1e-9, `mean_assistance_ratio ${done.mean_assistance_ratio}, the trials' mean ${mean}`);
      }

      const listed = expectJson(await ann.get(`/api/patients/${patient.id}/sessions`), 200, 'GET sessions').sessions.find((x) => x.id === s.id);
      for (const k of ['created_by', 'created_by_username', 'active_s', 'notes', 'reaches_done', 'reaches_reached', 'mean_assistance_ratio']) {
        assert.deepEqual(listed[k], done[k], `the list: ${k} as GET /api/sessions/{id}`);
      }
    });

    test('PATCH /api/sessions/{id} writes the notes; GET and the list return them', async () => {
      const text = 'Tired after the third set; no shoulder pain. Try active_assisted next week.';
      const patched = expectJson(await ann.request('PATCH', `/api/sessions/${done.id}`, { json: { notes: text } }), 200, 'PATCH notes');
      assert.equal(patched.notes, text);
      assert.equal(patched.id, done.id);
      assert.ok(!('movements' in patched), 'the answer is the session as a list shows it');
      const { notes: _n, movements: _m, duration_s: _d, ...rest } = done;
      const { notes: _pn, duration_s: _pd, ...patchedRest } = patched;
      assert.deepEqual(patchedRest, rest, 'nothing but the notes changed');
      assert.equal((await getSession(ann, done.id)).notes, text, 'GET returns them');
      const listed = expectJson(await ann.get(`/api/patients/${patient.id}/sessions`), 200, 'GET sessions').sessions.find((x) => x.id === done.id);
      assert.equal(listed.notes, text, 'the list returns them');
      const exported = expectJson(await ann.get(`/api/sessions/${done.id}/export?format=json`), 200, 'export');
      assert.equal(exported.session.notes, text, 'the export has them');

      const longest = 'n'.repeat(2000);
      assert.equal(expectJson(await ann.request('PATCH', `/api/sessions/${done.id}`, { json: { notes: longest } }), 200, 'notes of 2000').notes, longest);
      assert.equal(expectJson(await ann.request('PATCH', `/api/sessions/${done.id}`, { json: { notes: '' } }), 200, 'empty notes').notes, '');
      expectJson(await ann.request('PATCH', `/api/sessions/${done.id}`, { json: { notes: text } }), 200, 'PATCH back');

      const refusals = [
        [{ notes: 'x'.repeat(2001) }, 'invalid_field', 'notes'],
        [{ notes: 5 }, 'invalid_field', 'notes'],
        [{ notes: 'fine', state: 'completed' }, 'unknown_field', 'state'],
        [{ mood: 'good' }, 'unknown_field', 'mood'],
        [{}, 'missing_field', 'notes'],
      ];
      for (const [body, code, field] of refusals) {
        expectError(await ann.request('PATCH', `/api/sessions/${done.id}`, { json: body }), 422, code, field, `PATCH ${JSON.stringify(body).slice(0, 60)}`);
      }
      assert.equal((await getSession(ann, done.id)).notes, text, 'no refused PATCH changed the notes');
      expectError(await bob.request('PATCH', `/api/sessions/${done.id}`, { json: { notes: 'bob was here' } }), 404, 'not_found', undefined, 'bob: PATCH');
      expectError(await ann.request('PATCH', '/api/sessions/987654', { json: { notes: 'x' } }), 404, 'not_found', undefined, 'PATCH an unknown session');
      assert.equal((await getSession(server, done.id)).notes, text, 'bob changed nothing');
    });

    test('notes written before a session starts are kept through its run', async () => {
      const s = await createSession(ann, patient.id);
      const patched = expectJson(await ann.request('PATCH', `/api/sessions/${s.id}`, { json: { notes: 'planned: passive warm-up' } }), 200, 'PATCH a created session');
      assert.equal(patched.state, 'created');
      assert.equal(patched.notes, 'planned: passive warm-up');
      await command(ann, s.id, 'start');
      await waitForState(ann, s.id, 'completed', 60_000);
      const ended = await waitForSettled(ann, s.id);
      assert.equal(ended.notes, 'planned: passive warm-up', 'the end of the session kept the notes');
      assert.ok(ended.active_s > 0);
    });

    test('progress: a date, ended_early and the medians per mode of each session, and the healthy band', async () => {
      // A realtime session e-stopped while it runs: ended early.
      const aborted = await createSession(ann, patient.id, { pacing: 'realtime' });
      await command(ann, aborted.id, 'start');
      await waitForState(ann, aborted.id, 'running', 10_000);
      await command(ann, aborted.id, 'estop');
      await waitForState(ann, aborted.id, 'aborted', 10_000);
      const abortedDone = await waitForSettled(ann, aborted.id);
      assert.equal(typeof abortedDone.active_s, 'number', 'an aborted session has its active time too');

      const body = expectJson(await ann.get(`/api/patients/${patient.id}/progress`), 200, 'GET progress');
      assert.equal(body.patient_id, patient.id);
      const sessions = expectJson(await ann.get(`/api/patients/${patient.id}/sessions`), 200, 'GET sessions').sessions;
      const byId = new Map(sessions.map((s) => [s.id, s]));
      assert.equal(body.sessions.length, sessions.length, 'every session of the patient');
      for (const entry of body.sessions) {
        const s = byId.get(entry.session_id);
        assert.ok(s, `session ${entry.session_id} is the patient's`);
        assert.equal(entry.date, s.started_at ?? s.created_at, `session ${s.id}: date is started_at, or created_at if it never started`);
        assert.equal(entry.ended_early, ['aborted', 'interrupted'].includes(s.state), `session ${s.id} (${s.state}): ended_early`);
        assert.equal(typeof entry.modes, 'object');
        let total = 0;
        for (const [mode, m] of Object.entries(entry.modes)) {
          assert.ok(['passive', 'active_assisted', 'active'].includes(mode), `a therapy mode: ${mode}`);
          assert.ok(Number.isInteger(m.trials) && m.trials > 0, `${mode}: trials`);
          assert.equal(typeof m.medians, 'object');
          total += m.trials;
        }
        assert.equal(total, entry.trials, `session ${s.id}: the modes' trials add up to its trials`);
      }
      const never = body.sessions.filter((e) => byId.get(e.session_id).started_at === null);
      assert.ok(never.length >= 1, 'a session that never started is listed too');
      for (const e of never) assert.deepEqual(e.modes, {}, 'with no modes');

      const completed = body.sessions.find((e) => e.session_id === done.id);
      assert.equal(completed.ended_early, false);
      assert.deepEqual(Object.keys(completed.modes), ['passive'], 'the demo plan is passive');
      assert.equal(completed.modes.passive.trials, completed.trials);
      assert.deepEqual(completed.modes.passive.medians, completed.medians, 'one mode: its medians are the session\'s');
      assert.ok(completed.trials > 0);
      const e = body.sessions.find((x) => x.session_id === aborted.id);
      assert.equal(e.ended_early, true, 'the e-stopped session ended early');
      assert.equal(e.state, 'aborted');

      const ref = body.reference;
      assert.equal(typeof ref.label, 'string');
      assert.ok(ref.label.length > 0, 'the band has a label');
      assert.match(ref.label, /simulated/i, `the label says the band is simulated: ${ref.label}`);
      assert.equal(ref.mode, 'active');
      assert.ok(Number.isInteger(ref.patients) && ref.patients >= 1, `patients: ${ref.patients}`);
      assert.equal(ref.patient_models.length, ref.patients, 'one model per simulated patient');
      assert.ok(Array.isArray(ref.plan.exercises) && ref.plan.exercises.length > 0, 'the plan the band was made with');
      const names = Object.keys(ref.metrics);
      assert.ok(names.length > 0, 'the band has metrics');
      for (const name of names) {
        assert.ok(body.metrics.includes(name), `${name} is one of the progress's metrics`);
        const { low, high } = ref.metrics[name];
        assert.ok(Number.isFinite(low) && Number.isFinite(high), `${name}: low ${low}, high ${high} are numbers`);
        assert.ok(low <= high, `${name}: low ${low} <= high ${high}`);
      }
      assert.ok('movement_time_s' in ref.metrics && ref.metrics.movement_time_s.low > 0, 'a healthy movement time');
      const again = expectJson(await bob.get(`/api/patients/${(await createPatient(bob, { display_name: 'CS-bob-2' })).id}/progress`), 200, 'progress of another patient');
      assert.deepEqual(again.reference, ref, 'the same band for every patient');
      assert.deepEqual(again.sessions, []);
    });
  });
});
